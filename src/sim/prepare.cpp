#include "sim/prepare.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

#include "backends/backend.h"
#include "core/error.h"
#include "io/tablet_csv.h"
#include "sim/fill.h"

namespace drumsim {

double bed_fill_fraction(const Model& model, const State& s) {
  if (!model.drum_enabled || s.n == 0) return 0;
  const double rd = model.drum_radius;
  // Column tops across the central 80 % of the chord, in columns one diameter wide.
  const double width = 2 * model.r_max;
  const int cols = std::max(1, static_cast<int>(1.6 * rd / width));
  std::vector<double> top(cols, -1e300);
  for (int i = 0; i < s.n; ++i) {
    const double x = s.pos[3 * i];
    const int c = static_cast<int>((x + 0.8 * rd) / width);
    if (c < 0 || c >= cols) continue;
    top[c] = std::max(top[c], s.pos[3 * i + 1] + model.radius[i]);
  }
  std::vector<double> tops;
  for (double t : top)
    if (t > -1e300) tops.push_back(t);
  if (tops.empty()) return 0;
  std::nth_element(tops.begin(), tops.begin() + tops.size() / 2, tops.end());
  const double h = std::clamp(tops[tops.size() / 2], -rd, rd);
  // Circular segment below y = h: area = R^2 acos(-h/R) + h sqrt(R^2 - h^2).
  const double area = rd * rd * std::acos(-h / rd) + h * std::sqrt(rd * rd - h * h);
  return area / (std::numbers::pi * rd * rd);
}

// A tablets.initial file the run cannot start from: a tablet that does not fit in the drum, lies
// beyond a wall or plane, or overlaps another by more than the instability guard allows
// (contact.max_overlap; the first step would fail as "unstable"). Names the file's lines.
namespace {

void check_initial_tablets(const std::string& file, const TabletSet& t, const Model& m) {
  auto at = [&](int i) {
    return file + (static_cast<std::size_t>(i) < t.source_line.size()
                       ? ":" + std::to_string(t.source_line[i])
                       : std::string()) +
           ": tablet " + std::to_string(t.id[i]) + " ";
  };
  char buf[320];
  const int n = t.size();
  double r_max = 0;
  for (int i = 0; i < n; ++i) {
    const double r = t.radius[i], x = t.pos[3 * i], y = t.pos[3 * i + 1], z = t.pos[3 * i + 2];
    r_max = std::max(r_max, r);
    const double allowed = m.max_overlap * r;
    if (m.drum_enabled) {
      if (r >= m.drum_radius) {
        std::snprintf(buf, sizeof buf, "(r = %g m) does not fit in the drum (radius %g m)", r,
                      m.drum_radius);
        throw InputError(at(i) + buf);
      }
      const double beyond = std::hypot(x, y) + r - m.drum_radius;
      if (beyond > allowed) {
        std::snprintf(buf, sizeof buf,
                      "reaches %.3g m beyond the drum wall (radius %g m); contact.max_overlap "
                      "allows %.3g m",
                      beyond, m.drum_radius, allowed);
        throw InputError(at(i) + buf);
      }
      if (m.end_walls != EndWalls::kNone && std::abs(z) + r - m.drum_half_length > allowed) {
        std::snprintf(buf, sizeof buf, "at z = %g m reaches beyond an end wall (z = +-%g m)", z,
                      m.drum_half_length);
        throw InputError(at(i) + buf);
      }
    }
    for (std::size_t k = 0; k < m.planes.size(); ++k) {
      const PlaneDef& pl = m.planes[k];
      const double d = (x - pl.point.x) * pl.normal.x + (y - pl.point.y) * pl.normal.y +
                       (z - pl.point.z) * pl.normal.z;
      if (r - d > allowed) {
        std::snprintf(buf, sizeof buf, "reaches %.3g m through planes[%zu]", r - d, k);
        throw InputError(at(i) + buf);
      }
    }
  }
  // Pairs, through a hash grid of cells >= the largest contact distance.
  const double cell = 2 * r_max;
  auto key = [cell](double x, double y, double z, int dx, int dy, int dz) {
    auto c = [cell](double v, int d) {  // 21 bits; far cells clamped (only more candidates)
      return static_cast<std::int64_t>(std::clamp(std::floor(v / cell), -1e6, 1e6)) + d +
             (1 << 20);
    };
    return (c(x, dx) << 42) ^ (c(y, dy) << 21) ^ c(z, dz);
  };
  std::unordered_map<std::int64_t, std::vector<int>> grid;
  for (int i = 0; i < n; ++i)
    grid[key(t.pos[3 * i], t.pos[3 * i + 1], t.pos[3 * i + 2], 0, 0, 0)].push_back(i);
  for (int i = 0; i < n; ++i) {
    const double* xi = &t.pos[3 * i];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(xi[0], xi[1], xi[2], dx, dy, dz));
          if (it == grid.end()) continue;
          for (int j : it->second) {
            if (j <= i) continue;
            const double* xj = &t.pos[3 * j];
            const double dist = std::hypot(xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]);
            const double overlap = t.radius[i] + t.radius[j] - dist;
            const double r_min = std::min(t.radius[i], t.radius[j]);
            if (overlap > m.max_overlap * r_min)
              throw InputError(at(i) + "and tablet " + std::to_string(t.id[j]) +
                               (static_cast<std::size_t>(j) < t.source_line.size()
                                    ? " (line " + std::to_string(t.source_line[j]) + ")"
                                    : std::string()) +
                               " overlap by " + std::to_string(std::lround(100 * overlap / r_min)) +
                               " % of the smaller radius (contact.max_overlap allows " +
                               std::to_string(std::lround(100 * m.max_overlap)) + " %)");
          }
        }
  }
}

}  // namespace

Prepared prepare(const Scene& scene, const SettleProgress& progress) {
  // Tablets: from the CSV, or the random fill sized by count or fill.
  TabletSet tablets;
  if (!scene.tablets.initial.empty()) {
    tablets = read_initial_csv(scene.tablets.initial);
  } else try {
    const std::int64_t count =
        scene.tablets.count > 0 ? scene.tablets.count : tablets_for_fill(scene);
    if (count < 1)
      throw InputError("tablets: the fill gives no tablets; raise tablets.fill or set count");
    if (count > kMaxTablets)
      throw InputError("tablets: " + std::to_string(count) + " tablets requested; the limit is " +
                       std::to_string(kMaxTablets) + " (it would need about " +
                       std::to_string(count * 600 / (1 << 20)) + " MiB); lower the count/fill");
    tablets = make_random_fill(scene, static_cast<int>(count), scene.simulation.seed);
  } catch (const InputError& e) {  // these name keys: say where the count was given
    for (const char* k : {"tablets.count", "tablets.fill"})
      if (std::find(scene.set_keys.begin(), scene.set_keys.end(), k) != scene.set_keys.end())
        throw InputError("command line (--set " + std::string(k) + "): " + e.what());
    if (scene.source_path.empty()) throw;
    throw InputError(scene.source_path + ": " + e.what());
  }
  double v_max = 0;
  for (int i = 0; i < tablets.size(); ++i)
    v_max = std::max(v_max, std::hypot(tablets.vel[3 * i], tablets.vel[3 * i + 1],
                                       tablets.vel[3 * i + 2]));

  Prepared p;
  p.timestep = resolve_time_step(scene, tablets.radius, v_max);
  p.model = compile_model(scene, tablets.radius, p.timestep.dt);
  if (!scene.tablets.initial.empty()) check_initial_tablets(scene.tablets.initial, tablets, p.model);
  p.state = make_state(tablets);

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
      dem->step(still, p.state, chunk);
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
