// From a Scene to a ready-to-rotate (Model, State): tablets from the fill or a CSV, the time step,
// and settling under gravity with the drum at rest (always with the DEM kernel, so every backend
// starts from the identical settled packing).
#pragma once
#include <functional>
#include <string>

#include "core/contact_history.h"
#include "core/model.h"
#include "core/scene.h"
#include "core/timestep.h"

namespace drumsim {

struct SettleReport {
  bool performed = false;     // false when the tablets came from tablets.initial
  double time = 0;            // settling time simulated [s]
  bool at_rest = false;       // fastest tablet below kRestSpeed at the end
  double max_speed = 0;       // fastest tablet at the end [m/s]
  double fill_fraction = 0;   // settled bulk bed volume / drum volume (NaN: no bed surface)
  double max_overlap_ratio = 0;
  double wall_s = 0;
};

inline constexpr double kRestSpeed = 0.005;         // [m/s]
inline constexpr double kMaxSettleFactor = 10.0;    // settle at most this x simulation.settle
inline constexpr std::int64_t kMaxTablets = 5'000'000;

struct Prepared {
  Model model;             // for rotation (omega from the scene)
  State state;             // settled, time = 0
  ContactHistory contacts;  // the settled bed's springs (tablets.initial: initial_contacts')
  TimeStepInfo timestep;
  SettleReport settle;
};

// Bulk fill of a bed at rest: the free-surface height (median over columns of the highest tablet
// tops, central 80 % of the chord) turned into the segment area below it x length / V_drum.
// Heights run against gravity's component across the drum's axis; NaN (null in summary.json)
// without a drum, or with gravity along the axis, where a bed has no such surface.
double bed_fill_fraction(const Model& model, const State& state);

// Progress callback while settling: (simulated settle time, fastest speed).
using SettleProgress = std::function<void(double, double)>;

// Called with the compiled model before settling (which can take minutes): a caller's checks
// of what needs only the model, such as the backend's settings.
using BeforeSettle = std::function<void(const Model&)>;

Prepared prepare(const Scene& scene, const SettleProgress& progress = {},
                 const BeforeSettle& before_settle = {});

}  // namespace drumsim
