// The user-facing description of a run, as parsed and validated from a scene file (SI units).
// Every field has its default here; the schema (names, ranges, docs) lives in io/scene_schema.cpp,
// which is the single place that maps TOML keys onto these fields.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/vec3.h"

namespace drumsim {

struct MaterialDef {
  double density = 2690.0;         // [kg/m^3]
  double youngs_modulus = 1.0e5;   // [Pa]
  double poisson_ratio = 0.3;      // [-]
  double restitution = 0.9;        // normal coefficient of restitution e, (0, 1]
  double friction = 0.3;           // Coulomb sliding friction mu [-]
};

struct SimulationDef {
  double duration = 10.0;  // drum rotation time after settling [s] (the paper's T0)
  double settle = 1.0;     // minimum settling time under gravity before rotation [s]
  double dt = 0.0;         // time step [s]; 0 means "auto"
  std::uint64_t seed = 1;  // seeds the random fill
};

struct WorldDef {
  Vec3 gravity{0.0, -9.81, 0.0};  // [m/s^2]
};

enum class EndWalls { kRotating, kStationary, kNone };

struct DrumDef {
  bool enabled = true;
  double diameter = 0.060;  // inner diameter [m]
  double length = 0.060;    // axial length [m]; axis = z, from -L/2 to +L/2
  double rpm = 50.0;        // rotation about +z [rev/min]
  EndWalls end_walls = EndWalls::kRotating;
};

struct TabletsDef {
  double diameter = 0.004;          // mean diameter [m]
  double diameter_std = 0.0;        // standard deviation of a normal size distribution [m]
  int count = 0;                    // number of tablets; 0 means "from fill"
  double fill = 0.30;               // bulk bed volume / drum volume, used when count = 0
  double packing_fraction = 0.60;   // solid fraction of the bulk bed, turns fill into count
  std::string initial;              // CSV of initial tablets (replaces the random fill)
  std::string initial_contacts;     // CSV of their contacts' springs (needs initial)
};

struct PlaneDef {
  Vec3 point;   // a point on the plane [m]
  Vec3 normal;  // points into the half-space where tablets live (normalised on parse)
};

enum class TangentialDamping { kHertzMindlin, kTsuji };
enum class DampingCalibration { kExact, kClosedForm };
enum class SlipDirection { kSpring, kVelocity };

struct ContactDef {
  TangentialDamping tangential_damping = TangentialDamping::kHertzMindlin;
  SlipDirection slip_direction = SlipDirection::kSpring;
  DampingCalibration damping_calibration = DampingCalibration::kExact;
  double max_overlap = 0.75;  // instability guard: overlap / smaller radius that stops a run
};

enum class SprayCenter { kSurface, kPoint };
enum class SprayDirection { kSurfaceNormal, kVertical, kVector };

struct SprayDef {
  double diameter = 0.016;  // spray circle diameter [m]
  double threshold = 0.5;   // alpha above which a tablet counts as sprayed
  SprayCenter center_mode = SprayCenter::kSurface;
  Vec3 center;              // used when center_mode == kPoint [m]
  SprayDirection direction_mode = SprayDirection::kSurfaceNormal;
  Vec3 direction{0, -1, 0}; // used when direction_mode == kVector (towards the bed)
  double smoothing = 0.2;   // time constant of the running fit placing a "surface" zone [s]
};

struct AnalysisDef {
  double start = 0.0;                 // skip this much rotation time before counting [s]
  double debounce = 0.0;              // events closer than this merge (debounced stats) [s]
  // Tablets whose alpha(t) goes to alpha_trace.csv; empty: three chosen at the first frame, the
  // highest near the axial middle (CoatingAnalysis::auto_trace_tablets).
  std::vector<int> alpha_trace_ids;
  double repose_tolerance_deg = 1.0;  // steady state: angle stays within this band
  double cov_fit_start = 0.0;         // CoV(t) power-law fit from this coating time [s]; 0 = auto
  double repose_window = 0.0;         // steady state: moving-average width [s]; 0 = auto
};

struct OutputDef {
  double trajectory_interval = 0.05;  // [s]; 0 disables trajectory.csv
  double sample_interval = 0.002;     // analysis sampling [s]
  double frame_interval = 0.0;        // PNG frames [s]; 0 disables frames
  double checkpoint_interval = 0.0;   // [s]; 0 disables checkpoints
  int trajectory_precision = 9;       // significant digits in trajectory.csv
};

enum class RenderCamera { kEnd, kOblique, kNozzle };
enum class RenderColor { kUniform, kId, kAlpha, kCoating, kSpeed };

struct RenderDef {
  int width = 800;   // [px]
  int height = 600;  // [px]
  RenderCamera camera = RenderCamera::kEnd;
  RenderColor color = RenderColor::kCoating;
};

enum class BulletDrumShape { kBoxes, kMesh };

struct BulletDef {
  double dt = 5.0e-4;          // Bullet's longest internal step [s]
  int solver_iterations = 20;
  bool split_impulse = true;
  double rolling_friction = 0.0;  // Bullet rolling friction [m]
  BulletDrumShape drum_shape = BulletDrumShape::kBoxes;  // how the drum wall is built
  int wall_segments = 72;      // facets around the drum circumference
  double restitution_threshold_steps = 5.0;  // no restitution below this x |g| dt approach [-]
};

struct Scene {
  std::string name;         // file stem, e.g. "yamane1995"
  std::string source_path;  // where it was read from ("" when built in code)
  std::vector<std::string> set_keys;  // keys given by --set (errors blame the command line)
  std::map<std::string, int, std::less<>> key_lines;  // line of each key read from the file
  SimulationDef simulation;
  WorldDef world;
  DrumDef drum;
  MaterialDef tablet_material;
  MaterialDef wall_material;
  TabletsDef tablets;
  std::vector<PlaneDef> planes;
  ContactDef contact;
  SprayDef spray;
  AnalysisDef analysis;
  OutputDef output;
  RenderDef render;
  BulletDef bullet;
};

// The files a scene takes its tablets from, with their keys: tablets.initial and
// tablets.initial_contacts (empty when not given).
inline std::array<std::pair<const char*, std::string*>, 2> initial_files(Scene& s) {
  return {{{"tablets.initial", &s.tablets.initial},
           {"tablets.initial_contacts", &s.tablets.initial_contacts}}};
}

// Whether the --set key `given` gave `key`: the key itself, a table above it ("drum" gives
// "drum.rpm", "planes" gives "planes[0].normal"), or a key below it (a rule about a table).
inline bool set_gives(std::string_view given, std::string_view key) {
  auto starts = [](std::string_view s, std::string_view head, char next) {
    return s.size() > head.size() && s.substr(0, head.size()) == head && s[head.size()] == next;
  };
  return given == key || starts(key, given, '.') || starts(key, given, '[') ||
         starts(given, key, '.');
}

// Of the --set keys `set`, the one that gave `key` (set_gives), the closest to it when several
// did: the key itself, else the nearest table above it ("drum.rpm" before "drum" for
// "drum.rpm.x"), else the nearest key below it; null when none.
template <class Keys>
const std::string* set_giving(const Keys& set, std::string_view key) {
  const std::string* best = nullptr;
  std::size_t best_distance = 0;
  for (const std::string& given : set) {
    if (!set_gives(given, key)) continue;
    // 0 for the key, its length below the table for a table above, more for a key below
    const std::size_t distance =
        given.size() <= key.size() ? key.size() - given.size() : key.size() + given.size();
    if (!best || distance < best_distance) {
      best = &given;
      best_distance = distance;
    }
  }
  return best;
}

// The prefix of an error about `keys`: "command line (--set KEY): " for the first of them given
// by --set (KEY: set_giving), else "FILE:LINE: " with the line of the first of them, in the order
// given, written in the file, else "FILE: " (all at their defaults), else "" (a scene built in
// code).
inline std::string where_given(const Scene& scene, std::initializer_list<std::string_view> keys) {
  for (std::string_view k : keys)
    if (const std::string* given = set_giving(scene.set_keys, k))
      return "command line (--set " + *given + "): ";
  if (scene.source_path.empty()) return std::string();
  for (std::string_view k : keys)
    if (const auto at = scene.key_lines.find(k); at != scene.key_lines.end())
      return scene.source_path + ":" + std::to_string(at->second) + ": ";
  return scene.source_path + ": ";
}

}  // namespace drumsim
