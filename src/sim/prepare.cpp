#include "sim/prepare.h"

#include <algorithm>
#include <limits>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "backends/backend.h"
#include "core/error.h"
#include "core/overlap_scan.h"
#include "core/timestep.h"
#include "io/tablet_csv.h"
#include "sim/fill.h"

namespace drumsim {

double bed_fill_fraction(const Model& model, const State& s) {
  // Heights along gravity's component across the drum's axis (z); a bed needs one.
  const double gx = model.gravity.x, gy = model.gravity.y, g_across = std::hypot(gx, gy);
  if (!model.drum_enabled || s.n == 0 || !(g_across > 1e-6 * norm(model.gravity)))
    return std::numeric_limits<double>::quiet_NaN();
  const double down[2] = {gx / g_across, gy / g_across}, across[2] = {-down[1], down[0]};
  const double rd = model.drum_radius;
  // Column tops across the central 80 % of the chord, in columns one diameter wide.
  const double width = 2 * model.r_max;
  const int cols = std::max(1, static_cast<int>(1.6 * rd / width));
  std::vector<double> top(cols, -1e300);
  for (int i = 0; i < s.n; ++i) {
    const double x = s.pos[3 * i], y = s.pos[3 * i + 1];
    const int c = static_cast<int>((x * across[0] + y * across[1] + 0.8 * rd) / width);
    if (c < 0 || c >= cols) continue;
    top[c] = std::max(top[c], -(x * down[0] + y * down[1]) + model.radius[i]);
  }
  std::vector<double> tops;
  for (double t : top)
    if (t > -1e300) tops.push_back(t);
  if (tops.empty()) return 0;
  std::nth_element(tops.begin(), tops.begin() + tops.size() / 2, tops.end());
  const double h = std::clamp(tops[tops.size() / 2], -rd, rd);
  // Circular segment below height h: area = R^2 acos(-h/R) + h sqrt(R^2 - h^2).
  const double area = rd * rd * std::acos(-h / rd) + h * std::sqrt(rd * rd - h * h);
  return area / (std::numbers::pi * rd * rd);
}

namespace {

// The error prefix of tablet i of a tablets.initial file: "FILE:LINE: tablet ID ".
std::string initial_row(const std::string& file, const TabletSet& t, int i) {
  return file + (static_cast<std::size_t>(i) < t.source_line.size()
                     ? ":" + std::to_string(t.source_line[i])
                     : std::string()) +
         ": tablet " + std::to_string(t.id[i]) + " ";
}

// The fastest tablet's speed, after refusing one too fast for the stiffness: its head-on Hertz
// impact (elastic: the most a dashpot allows) on a wall, or on a tablet like it at rest (m* =
// m/2, R* = r/2), would overlap more than a whole radius, which no contact law holds; its first
// impact would stop the run as "unstable" whatever the dt (1e6 m/s did at step 1, exit 1;
// 2026-12-17 audit). Below that the run-time guard decides (contact.max_overlap): an oblique
// impact overlaps less than a head-on one. Checked before the time step, which such a speed
// shortens past any step count.
double check_initial_speeds(const Scene& scene, const std::string& file, const TabletSet& t) {
  int fastest = -1;
  double v_max = 0;
  for (int i = 0; i < t.size(); ++i) {
    const double v = std::hypot(t.vel[3 * i], t.vel[3 * i + 1], t.vel[3 * i + 2]);
    if (v > v_max) v_max = v, fastest = i;
  }
  if (fastest < 0) return 0;
  const double r = t.radius[fastest];
  const double mass = scene.tablet_material.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double wall =
      scene.drum.enabled || !scene.planes.empty()
          ? hertz_peak_overlap(
                mass, r, make_pair_law(scene.tablet_material, scene.wall_material, 1, 0).e_star,
                v_max)
          : 0.0;
  const double pair =
      t.size() > 1
          ? hertz_peak_overlap(
                0.5 * mass, 0.5 * r,
                make_pair_law(scene.tablet_material, scene.tablet_material, 1, 0).e_star, v_max)
          : 0.0;
  const double peak = std::max(wall, pair) / r;
  if (peak > 1.0) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "moves at %.3g m/s: a head-on impact at that speed would overlap %.3g %% of "
                  "its radius, more than the whole radius, too fast for the tablets' stiffness "
                  "(material.*.youngs_modulus; the run stops at contact.max_overlap = %.0f %%); "
                  "no time step changes that",
                  v_max, 100 * peak, 100 * scene.contact.max_overlap);
    throw InputError(initial_row(file, t, fastest) + buf);
  }
  return v_max;
}

// A tablets.initial file the run cannot start from: a tablet that does not fit in the drum, or
// one that reaches through a wall or plane, or into another, by more than the instability guard
// allows (contact.max_overlap, measured as the guard does: the first step would fail as
// "unstable"). Names the file's lines.
void check_initial_tablets(const std::string& file, const TabletSet& t, const Model& m) {
  auto at = [&](int i) { return initial_row(file, t, i); };
  char buf[320];
  for (int i = 0; i < t.size(); ++i)
    if (m.drum_enabled && t.radius[i] >= m.drum_radius) {
      std::snprintf(buf, sizeof buf, "(r = %g m) does not fit in the drum (radius %g m)",
                    t.radius[i], m.drum_radius);
      throw InputError(at(i) + buf);
    }
  const OverlapScan worst = OverlapScanner().scan(m, t.pos.data());
  if (worst.ratio <= m.max_overlap) return;
  const long pct = std::lround(100 * worst.ratio), limit = std::lround(100 * m.max_overlap);
  if (worst.j < 0) {
    const double* x = &t.pos[3 * worst.i];
    std::snprintf(buf, sizeof buf,
                  "at (%g, %g, %g) m reaches %.3g m (%ld %% of its radius) through a wall or "
                  "plane (contact.max_overlap allows %ld %%)",
                  x[0], x[1], x[2], worst.ratio * t.radius[worst.i], pct, limit);
    throw InputError(at(worst.i) + buf);
  }
  const int i = std::min(worst.i, worst.j), j = std::max(worst.i, worst.j);
  throw InputError(at(i) + "and tablet " + std::to_string(t.id[j]) +
                   (static_cast<std::size_t>(j) < t.source_line.size()
                        ? " (line " + std::to_string(t.source_line[j]) + ")"
                        : std::string()) +
                   " overlap by " + std::to_string(pct) +
                   " % of the smaller radius (contact.max_overlap allows " +
                   std::to_string(limit) + " %)");
}

// For read_contacts_csv: whether a listed contact touches in the packing (a contacts file of
// another packing was accepted when its ids matched; 2026-12-17 walkthrough). Touching: a gap
// of at most 1e-6 of the radii, for positions written to 17 digits.
ContactCheck contact_gap(const Model& m, const TabletSet& t) {
  return [&m, &t](int kind, int i, int other) -> std::string {
    const double* x = &t.pos[3 * static_cast<std::size_t>(i)];
    const double r = t.radius[i];
    double gap = 0, tol = 1e-6 * r;
    if (kind == 0) {
      const double* y = &t.pos[3 * static_cast<std::size_t>(other)];
      gap = std::hypot(x[0] - y[0], x[1] - y[1], x[2] - y[2]) - r - t.radius[other];
      tol += 1e-6 * t.radius[other];
    } else if (!m.has_wall(other)) {
      return "the scene has no such wall";
    } else {
      gap = -m.wall_overlap(other, x, r);
    }
    if (gap <= tol) return "";
    char why[200];
    std::snprintf(why, sizeof why,
                  "they do not touch in tablets.initial (%.3g m apart): the springs are of "
                  "another packing",
                  gap);
    return why;
  };
}

}  // namespace

Prepared prepare(const Scene& scene, const SettleProgress& progress,
                 const BeforeSettle& before_settle) {
  // Tablets: from the CSV, or the random fill sized by count or fill.
  TabletSet tablets;
  if (!scene.tablets.initial.empty()) {
    tablets = read_initial_csv(scene.tablets.initial);
  } else {
    // These name keys: say where the count was given (the fill's own errors name theirs).
    const std::string where = where_given(scene, {"tablets.count", "tablets.fill"});
    const std::int64_t count =
        scene.tablets.count > 0 ? scene.tablets.count : tablets_for_fill(scene);
    if (count < 1)
      throw InputError(where + "tablets: the fill gives no tablets; raise tablets.fill or set "
                       "count");
    if (count > kMaxTablets)
      throw InputError(where + "tablets: " + std::to_string(count) +
                       " tablets requested; the limit is " + std::to_string(kMaxTablets) +
                       " (it would need about " + std::to_string(count * 800 / (1 << 20)) +
                       " MiB); lower the count/fill");
    tablets = make_random_fill(scene, static_cast<int>(count), scene.simulation.seed);
  }
  const double v_max = check_initial_speeds(scene, scene.tablets.initial, tablets);

  Prepared p;
  p.timestep = resolve_time_step(scene, tablets.radius, v_max);
  p.model = compile_model(scene, tablets.radius, p.timestep.dt);
  if (!scene.tablets.initial.empty())
    check_initial_tablets(scene.tablets.initial, tablets, p.model);
  p.state = make_state(tablets);
  if (!scene.tablets.initial_contacts.empty())  // the packing's springs, as a run wrote them
    p.contacts = read_contacts_csv(scene.tablets.initial_contacts, tablets.id,
                                   p.model.wall_count(), contact_gap(p.model, tablets));
  if (before_settle) before_settle(p.model);

  // Settle the random fill with the drum at rest, until the fastest tablet is below kRestSpeed.
  if (scene.tablets.initial.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    Model still = p.model;
    still.omega = 0;
    BackendOptions opts;
    auto dem = make_backend("dem", opts);
    dem->init(still, p.state);
    const double t_min = scene.simulation.settle;
    const double t_max = std::max(kMaxSettleFactor * scene.simulation.settle, 0.5);
    check_step_count(scene, "simulation.settle", t_min, t_max, p.timestep);
    const int chunk = std::max(1, static_cast<int>(std::lround(0.02 / still.dt)));
    SettleReport& r = p.settle;
    r.performed = true;
    for (;;) {
      try {
        dem->step(still, p.state, chunk);
      } catch (const RunError& e) {  // (its time read like the rotation's)
        throw RunError(std::string("while settling the bed: ") + e.what());
      }
      r.time += chunk * still.dt;
      r.max_speed = 0;
      for (int i = 0; i < p.state.n; ++i)
        r.max_speed = std::max(r.max_speed, std::hypot(p.state.vel[3 * i], p.state.vel[3 * i + 1],
                                                       p.state.vel[3 * i + 2]));
      if (progress) progress(r.time, r.max_speed);
      r.at_rest = r.max_speed < kRestSpeed;
      if ((r.time >= t_min && r.at_rest) || r.time >= t_max) break;
    }
    r.max_overlap_ratio = dem->max_overlap_ratio();
    p.contacts = dem->contact_history();  // the rotation continues from them, not from zero
    r.fill_fraction = bed_fill_fraction(p.model, p.state);
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Rotation starts from rest at t = 0 with the drum at angle 0.
    std::fill(p.state.vel.begin(), p.state.vel.end(), 0.0);
    std::fill(p.state.omega.begin(), p.state.omega.end(), 0.0);
  }
  p.state.time = 0;
  p.state.step = 0;
  p.state.drum_angle = 0;
  return p;
}

}  // namespace drumsim
