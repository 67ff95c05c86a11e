// Bounce checks and bed-angle diagnostics of `drumsim compare` (see compare.h).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

#include "backends/backend.h"
#include "cli/compare.h"
#include "core/error.h"
#include "core/timestep.h"
#include "io/tablet_csv.h"

namespace drumsim::compare {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// A check's steps at most (10 s or so of one Bullet tablet): a backend.bullet.dt of 1e-12 s would
// have made the checks take 10^11 steps, after the runs had refused it.
constexpr double kMaxCheckSteps = 1e7;

// One or two tablets under a backend, without a drum.
struct Rig {
  Model model;
  State state;
  std::unique_ptr<Backend> backend;
  const std::atomic<bool>* stop = nullptr;  // Ctrl-C: throws Interrupted at the next step
  // Refuses a check of `duration` that would take more than kMaxCheckSteps steps.
  void budget(double duration) const {
    if (duration / model.dt <= kMaxCheckSteps) return;
    char buf[200];
    std::snprintf(buf, sizeof buf, "the bounce check needs %.3g steps of %.3g s (at most %.0e)",
                  duration / model.dt, model.dt, kMaxCheckSteps);
    throw RunError(buf);
  }
  void step() {
    if (stop && stop->load()) throw Interrupted("interrupted during the bounce checks");
    backend->step(model, state, 1);
  }
};

// The scene's materials, size and time step without its drum and planes. Bullet steps with its
// own backend.bullet.dt (one Bullet step per call); every other backend with the scene's dt.
Rig make_rig(const Scene& bare, const TabletSet& tablets, const std::string& backend,
             const std::atomic<bool>* stop) {
  const TimeStepInfo ts = resolve_time_step(bare, tablets.radius, 0.5);
  Rig rig;
  rig.model = compile_model(bare, tablets.radius, backend == "bullet" ? bare.bullet.dt : ts.dt);
  rig.state = make_state(tablets);
  BackendOptions opts;
  opts.bullet = bare.bullet;
  rig.stop = stop;
  rig.backend = make_backend(backend, opts);
  rig.backend->init(rig.model, rig.state);
  return rig;
}

TabletSet tablets_at(const std::vector<Vec3>& pos, const std::vector<Vec3>& vel, double r) {
  TabletSet t;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    t.id.push_back(static_cast<int>(k));
    t.radius.push_back(r);
    for (double c : {pos[k].x, pos[k].y, pos[k].z}) t.pos.push_back(c);
    for (double c : {vel[k].x, vel[k].y, vel[k].z}) t.vel.push_back(c);
    for (int d = 0; d < 3; ++d) t.omega.push_back(0.0);
  }
  return t;
}

// Drop from 5 radii above a plane normal to gravity; apex of the first rebound.
DropCheck drop_check(const Scene& scene, const std::string& backend, double& dt,
                     const std::atomic<bool>* stop) {
  Scene bare = scene;
  bare.drum.enabled = false;
  const double g = norm(scene.world.gravity) > 0 ? norm(scene.world.gravity) : 9.81;
  const Vec3 up = norm(scene.world.gravity) > 0 ? normalized(-scene.world.gravity) : Vec3{0, 1, 0};
  bare.world.gravity = up * -g;
  bare.planes = {PlaneDef{Vec3{}, up}};
  const double r = 0.5 * scene.tablets.diameter;
  DropCheck c;
  c.drop_height = 5 * r;
  c.impact_speed = std::sqrt(2 * g * c.drop_height);
  c.target = scene.wall_material.restitution * scene.wall_material.restitution;
  Rig rig = make_rig(bare, tablets_at({up * (r + c.drop_height)}, {Vec3{}}, r), backend, stop);
  dt = rig.model.dt;
  const double t_max = 4 * c.impact_speed / g + 0.05;
  rig.budget(t_max);
  bool bounced = false;
  double apex = 0;
  for (double t = 0; t < t_max; t += rig.model.dt) {
    rig.step();
    const double height = dot(rig.state.position(0), up) - r;
    const double v_up = dot(rig.state.velocity(0), up);
    if (!bounced) {
      bounced = v_up > 0;
      continue;
    }
    apex = std::max(apex, height);
    if (v_up <= 0) break;
  }
  c.rebound_height = apex;
  c.ratio = apex / c.drop_height;
  return c;
}

// Two tablets approaching at 0.4 m/s along x, a quarter radius apart, no gravity.
HeadOnCheck head_on_check(const Scene& scene, const std::string& backend,
                          const std::atomic<bool>* stop) {
  Scene bare = scene;
  bare.drum.enabled = false;
  bare.planes.clear();
  bare.world.gravity = Vec3{};
  const double r = 0.5 * scene.tablets.diameter, gap = 0.25 * r;
  HeadOnCheck c;
  c.approach_speed = 0.4;
  c.target = scene.tablet_material.restitution;
  const double x0 = r + 0.5 * gap, v0 = 0.5 * c.approach_speed;
  Rig rig = make_rig(bare, tablets_at({{-x0, 0, 0}, {x0, 0, 0}}, {{v0, 0, 0}, {-v0, 0, 0}}, r),
                     backend, stop);
  const Model& m = rig.model;
  const PairLaw& law = m.tablet_tablet;
  const double m_star = 0.5 * m.mass[0], r_star = 0.5 * r;
  c.hertz_contact_time = hertz_contact_time(m_star, r_star, law.e_star, c.approach_speed);
  c.hertz_peak_overlap = hertz_peak_overlap(m_star, r_star, law.e_star, c.approach_speed) / r;
  int contact_steps = 0;
  bool touched = false;
  rig.budget(0.1);
  for (double t = 0; t < 0.1; t += m.dt) {
    rig.step();
    const double overlap = 2 * r - norm(rig.state.position(1) - rig.state.position(0));
    if (overlap > 0) {
      touched = true;
      ++contact_steps;
      c.peak_overlap = std::max(c.peak_overlap, overlap / r);
    } else if (touched) {
      break;
    }
  }
  c.contact_time = contact_steps * m.dt;
  c.restitution = (rig.state.vel[3] - rig.state.vel[0]) / c.approach_speed;
  return c;
}

}  // namespace

BounceChecks run_bounce_checks(const Scene& scene, const std::string& backend,
                               const std::atomic<bool>* stop) {
  BounceChecks out;
  if (backend == "liggghts") {  // (it failed as "--backend liggghts needs a work directory")
    out.not_run = true;
    out.error = "the checks step one or two tablets in-process, one step per call; LIGGGHTS "
                "runs as a separate process (its deck's contact law, and its repose angle against "
                "the DEM backend's, are tested in tests/liggghts)";
    return out;
  }
  try {
    out.drop = drop_check(scene, backend, out.dt, stop);
    out.head_on = head_on_check(scene, backend, stop);
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

BedAngles bed_angles(const std::string& path, const Scene& scene, double t_from) {
  BedAngles out;
  const Vec3 g = scene.world.gravity;
  if (!(g.y < 0 && std::abs(g.x) < 1e-9 * -g.y && std::abs(g.z) < 1e-9 * -g.y)) {
    out.centroid_mean = out.surface_mean = NAN;
    return out;
  }
  const double sense = scene.drum.rpm >= 0 ? 1.0 : -1.0;
  const double rd = 0.5 * scene.drum.diameter, half_l = 0.5 * scene.drum.length;
  std::vector<double> centroid, surface;
  read_trajectory_csv(path, [&](const Frame& f) {
    const int n = static_cast<int>(f.id.size());
    if (f.t < t_from - 1e-9 || n == 0) return;
    // Centre of mass (weights r^3) seen from the axis, angle from straight down.
    double w = 0, cx = 0, cy = 0, r_mean = 0;
    for (int i = 0; i < n; ++i) {
      const double m = f.radius[i] * f.radius[i] * f.radius[i];
      w += m;
      cx += m * f.pos[3 * i];
      cy += m * f.pos[3 * i + 1];
      r_mean += f.radius[i] / n;
    }
    centroid.push_back(sense * std::atan2(cx / w, -cy / w) * kRadToDeg);
    // Column tops: columns 2 r wide across +-0.6 R_d, axial slices 4 r long away from the ends;
    // the median over slices ignores single saltating tablets.
    const double width = 2 * r_mean;
    const double usable = 2 * half_l - 4 * r_mean;  // one diameter off each end wall
    const int slices = usable > 0 ? std::max(1, static_cast<int>(usable / (4 * r_mean))) : 1;
    const double z0 = usable > 0 ? -half_l + 2 * r_mean : -half_l;
    const double slice = (usable > 0 ? usable : 2 * half_l) / slices;
    const int cols = std::max(1, static_cast<int>(1.2 * rd / width));
    std::vector<double> top(static_cast<std::size_t>(cols) * slices, -1e300);
    for (int i = 0; i < n; ++i) {
      const int c = static_cast<int>(std::floor((f.pos[3 * i] + 0.6 * rd) / width));
      const int s = static_cast<int>(std::floor((f.pos[3 * i + 2] - z0) / slice));
      if (c < 0 || c >= cols || s < 0 || s >= slices) continue;
      double& t = top[static_cast<std::size_t>(c) * slices + s];
      t = std::max(t, f.pos[3 * i + 1] + f.radius[i]);
    }
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int k = 0;
    for (int c = 0; c < cols; ++c) {
      std::vector<double> tops;
      for (int s = 0; s < slices; ++s)
        if (top[static_cast<std::size_t>(c) * slices + s] > -1e300)
          tops.push_back(top[static_cast<std::size_t>(c) * slices + s]);
      if (tops.empty()) continue;
      std::nth_element(tops.begin(), tops.begin() + tops.size() / 2, tops.end());
      const double x = -0.6 * rd + (c + 0.5) * width, y = tops[tops.size() / 2];
      sx += x; sy += y; sxx += x * x; sxy += x * y;
      ++k;
    }
    if (k >= 3) {
      const double slope = (k * sxy - sx * sy) / (k * sxx - sx * sx);
      surface.push_back(sense * std::atan(slope) * kRadToDeg);
    }
  });
  auto mean_std = [](const std::vector<double>& v, double& mean, double& sd) {
    if (v.empty()) {
      mean = sd = NAN;
      return;
    }
    mean = 0;
    for (double x : v) mean += x / v.size();
    sd = 0;
    for (double x : v) sd += (x - mean) * (x - mean) / v.size();
    sd = std::sqrt(sd);
  };
  mean_std(centroid, out.centroid_mean, out.centroid_std);
  mean_std(surface, out.surface_mean, out.surface_std);
  out.frames = static_cast<int>(centroid.size());
  return out;
}

}  // namespace drumsim::compare
