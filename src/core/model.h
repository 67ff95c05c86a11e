// Model: everything constant during a run, compiled from a Scene and the tablets' radii (SI).
// State: everything that changes, as structure-of-arrays. A backend advances a State under a
// Model; analysis and rendering read a State (plus Model geometry) and never see a backend.
#pragma once
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/page_vector.h"
#include "core/scene.h"
#include "core/vec3.h"

namespace drumsim {

// Contact constants of one interaction type (tablet-tablet or tablet-wall), Hertz-Mindlin.
// A wall is a sphere of infinite radius and mass: R* = R_i, m* = m_i.
struct PairLaw {
  double e_star = 0;      // effective Young's modulus E* [Pa]
  double g_star = 0;      // effective shear modulus G* [Pa]
  double alpha_star = 0;  // Tsuji dashpot factor with m*, calibrated so the impact gives e
  double beta_abs = 0;    // alpha* / sqrt(5): the Hertz-Mindlin damping ratio (tangential)
  double mu = 0;          // Coulomb friction coefficient
  double restitution = 1;
};

// Restitution of the dimensionless Tsuji-Hertz contact xi'' = -xi^{3/2} - a xi^{1/4} xi'
// (force clamped at zero: no attraction), entered at xi = 0, xi' = 1. Every Hertz-Tsuji impact
// maps onto it (delta = delta_0 xi, t = t_0 tau), so e depends on a = alpha* alone.
double tsuji_restitution(double alpha_star);
// The alpha* that gives restitution e exactly (inverse of tsuji_restitution, by bisection).
double tsuji_alpha_for_restitution(double e);
// The closed form sqrt(5) (-ln e) / sqrt(pi^2 + ln^2 e) (LIGGGHTS/EDEM): exact only without the
// no-attraction clamp; it overshoots e at low e (0.3 -> 0.40).
double closed_form_alpha(double e);

PairLaw make_pair_law(const MaterialDef& a, const MaterialDef& b, double restitution,
                      double friction, DampingCalibration calibration = DampingCalibration::kExact);

struct Model {
  // Tablets (n): constant per-tablet properties.
  int n = 0;
  PageVector<double> radius;       // [m] (n)
  PageVector<double> mass;         // [kg] (n)
  PageVector<double> inv_mass;     // [1/kg] (n)
  PageVector<double> inv_inertia;  // solid sphere 1/(2/5 m R^2) [1/(kg m^2)] (n)
  double r_min = 0, r_max = 0;     // [m]

  // Contact laws and their options.
  PairLaw tablet_tablet, tablet_wall;
  TangentialDamping tangential_damping = TangentialDamping::kHertzMindlin;
  SlipDirection slip_direction = SlipDirection::kSpring;
  double max_overlap = 0.75;  // guard: overlap / min(R_i, R_j)

  // World and geometry. Drum axis = z through the origin, z in [-L/2, L/2].
  Vec3 gravity;
  bool drum_enabled = true;
  double drum_radius = 0.03;       // [m]
  double drum_half_length = 0.03;  // [m]
  double omega = 0;                // drum angular speed about +z [rad/s]
  EndWalls end_walls = EndWalls::kRotating;
  std::vector<PlaneDef> planes;  // static planes, unit normals

  double dt = 1e-4;  // [s]

  // Wall slots per tablet (contact histories, initial_contacts.csv): 0 = the cylinder, 1 = the
  // end wall z = -L/2, 2 = the end wall z = +L/2, 3 + k = plane k.
  static constexpr int kCylinder = 0, kEndLow = 1, kEndHigh = 2, kFirstPlane = 3;
  int wall_count() const { return kFirstPlane + static_cast<int>(planes.size()); }
  // Whether wall slot w exists in this scene (no drum: no cylinder or ends; open ends: none).
  bool has_wall(int w) const {
    if (w >= kFirstPlane) return w < wall_count();
    return drum_enabled && (w == kCylinder || end_walls != EndWalls::kNone);
  }
  // How far a tablet of radius r centred at x reaches into (> 0) or stays clear of (< 0) wall
  // slot w, which has_wall(w).
  double wall_overlap(int w, const double* x, double r) const {
    if (w >= kFirstPlane) {
      const PlaneDef& p = planes[w - kFirstPlane];
      return r - ((x[0] - p.point.x) * p.normal.x + (x[1] - p.point.y) * p.normal.y +
                  (x[2] - p.point.z) * p.normal.z);
    }
    if (w == kCylinder) return std::hypot(x[0], x[1]) + r - drum_radius;
    return (w == kEndLow ? -x[2] : x[2]) + r - drum_half_length;
  }
};

// Where a tablet centred at x is against the drum (the backends' guards): inside, through its
// walls (a tablet that tunnelled: the run is unstable), or past an open end (drum.end_walls =
// "none": it fell out of the drum).
enum class DrumExit { kInside, kThroughWall, kOpenEnd };
inline DrumExit drum_exit(const Model& m, double x, double y, double z) {
  if (!m.drum_enabled) return DrumExit::kInside;
  if (x * x + y * y > m.drum_radius * m.drum_radius) return DrumExit::kThroughWall;
  if (std::abs(z) <= m.drum_half_length) return DrumExit::kInside;
  return m.end_walls == EndWalls::kNone ? DrumExit::kOpenEnd : DrumExit::kThroughWall;
}
// The guards' message for a tablet that fell out of an open end (no smaller dt helps).
std::string fell_out_message(const Model& m, int id, double t, double z);

// Changing state, structure of arrays. Orientation quaternions are (w, x, y, z).
struct State {
  int n = 0;
  PageVector<int> id;        // user-visible tablet id (n)
  PageVector<double> pos;    // centre, world frame [m] (n x 3)
  PageVector<double> vel;    // [m/s] (n x 3)
  PageVector<double> omega;  // angular velocity, world frame [rad/s] (n x 3)
  PageVector<double> quat;   // orientation (n x 4)
  double time = 0;           // since rotation start [s] (negative while settling)
  std::int64_t step = 0;     // steps taken since rotation start
  double drum_angle = 0;     // [rad]

  void resize(int count);
  Vec3 position(int i) const { return Vec3::load(&pos[3 * i]); }
  Vec3 velocity(int i) const { return Vec3::load(&vel[3 * i]); }
};

// Tablets as read from a CSV or produced by the fill: the input to compile_model + State.
struct TabletSet {
  std::vector<int> id;
  std::vector<double> radius, pos, vel, omega;  // (n), (n x 3) ...
  std::vector<long> source_line;  // read from a CSV: each tablet's line in it; else empty
  int size() const { return static_cast<int>(radius.size()); }
};

// Builds the Model for `scene` with the given tablet radii; dt must already be resolved.
Model compile_model(const Scene& scene, std::span<const double> radius, double dt);

// A State at rest-orientation from a tablet set.
State make_state(const TabletSet& tablets);

// FNV-1a hash of every changing quantity of a State (ids, positions, velocities, angular
// velocities, orientations, step): equal hashes mean bit-identical states.
std::uint64_t state_hash(const State& s);

// Number of tablets a bulk fill fraction stands for: N = fill V_drum phi / V_tablet.
std::int64_t tablets_for_fill(const Scene& scene);

}  // namespace drumsim
