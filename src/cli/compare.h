// Pieces of `drumsim compare` (cmd_compare*.cpp): the same scene through several backends from
// one shared settled packing per seed, the per-backend bounce checks, and the report
// (compare.md for people, compare.csv and compare.json for tools).
#pragma once
#include <atomic>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scene.h"

namespace drumsim::compare {

// --- Bounce checks (cmd_compare_checks.cpp) -------------------------------------------------

// A tablet of the scene's size dropped from rest onto a static plane of the wall material:
// rebound apex height / drop height, expected e_wall^2 (no air, no spin).
struct DropCheck {
  double drop_height = 0;     // gap between tablet and plane at release [m]
  double impact_speed = 0;    // sqrt(2 g h) [m/s]
  double rebound_height = 0;  // apex gap after the first bounce [m]
  double ratio = 0;           // rebound_height / drop_height
  double target = 0;          // e_wall^2
};

// Two tablets meeting head-on without gravity: e = separation / approach speed, expected the
// tablet material's e; contact duration and peak overlap against elastic Hertz estimates.
struct HeadOnCheck {
  double approach_speed = 0;     // relative [m/s]
  double restitution = 0;        // measured e
  double target = 0;             // tablet e
  double contact_time = 0;       // time with overlap > 0 [s] (0: resolved within one step)
  double hertz_contact_time = 0; // elastic Hertz estimate at the approach speed [s]
  double peak_overlap = 0;       // largest overlap / radius
  double hertz_peak_overlap = 0; // elastic Hertz estimate / radius
};

struct BounceChecks {
  DropCheck drop;
  HeadOnCheck head_on;
  double dt = 0;      // step the checks ran with [s] (Bullet: backend.bullet.dt)
  std::string error;  // non-empty when a check could not run
  bool not_run = false;  // not run at all for this backend (error says why)
};

// Runs both checks through `backend` with the scene's materials, gravity, size and steps. A check
// that cannot run (or would take more than 10^7 steps) leaves its reason in `error`; `stop`
// set (Ctrl-C) throws Interrupted.
BounceChecks run_bounce_checks(const Scene& scene, const std::string& backend,
                               const std::atomic<bool>* stop = nullptr);

// --- Bed diagnostics from a trajectory (cmd_compare_checks.cpp) ------------------------------

// Backend-neutral bed angles over the frames with t >= t_from (mean and std over frames), in
// degrees, positive when the bed is lifted in the drum's sense of rotation. NaN when there are
// no frames or gravity is not along -y.
//   centroid: angle of the bed's centre of mass from the downward vertical through the axis;
//   surface:  least-squares line through the column tops (median over axial slices) across the
//             central 60 % of the chord.
struct BedAngles {
  double centroid_mean = 0, centroid_std = 0;
  double surface_mean = 0, surface_std = 0;
  int frames = 0;
};
BedAngles bed_angles(const std::string& trajectory_csv, const Scene& scene, double t_from);

// --- Report (cmd_compare_report.cpp) ---------------------------------------------------------

// One finished (or failed) run.
struct RunRecord {
  std::string backend;
  int seed_index = 0;
  std::uint64_t seed = 0;
  std::string dir;           // relative to the output directory
  bool dir_kept = true;      // false when the run's setup was refused (its directory removed)
  nlohmann::json summary;    // summary.json plus the compare diagnostics; null when failed
  std::string error;
};

struct ReportInput {
  std::string command;                // the command line, for the record
  std::string scene_path;
  const Scene* scene = nullptr;       // the scene of seed 0
  std::vector<std::string> backends;  // the first is the reference for relative differences
  std::vector<RunRecord> runs;
  std::vector<std::pair<std::string, BounceChecks>> checks;  // per backend
  bool interrupted = false;
};

// Builds compare.json's content (the md and csv are rendered from it).
nlohmann::json build_report(const ReportInput& in);
void write_report(const std::string& dir, const nlohmann::json& report);

}  // namespace drumsim::compare
