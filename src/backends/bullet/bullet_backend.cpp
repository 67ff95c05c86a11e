// Time mapping: each Backend::step(n) advances exactly T = n * model.dt, in k = ceil(T / dt_b)
// equal Bullet steps of h = T / k <= dt_b (dt_b = backend.bullet.dt), so observers see the same
// instants as with the DEM kernel and Bullet never steps longer than asked.
#include "backends/bullet/bullet_backend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "backends/bullet/bullet_world.h"
#include "core/error.h"

namespace drumsim {
namespace {

class BulletBackend final : public Backend {
 public:
  explicit BulletBackend(const BackendOptions& options) : def_(options.bullet) {}
  std::string_view name() const override { return "bullet"; }

  void init(const Model& model, const State& initial) override {
    check_settings(model);
    world_.reset();  // Bullet's globals are re-set by the new world
    world_ = std::make_unique<bullet::World>(model, initial, def_);
    max_overlap_ = 0;
    own_steps_ = 0;
    t0_ = initial.time;
  }

  void step(const Model& model, State& s, int n_steps) override {
    if (n_steps <= 0) return;
    const double span = n_steps * model.dt;
    const int k = std::max(1, static_cast<int>(std::ceil(span / def_.dt * (1 - 1e-12))));
    const double h = span / k;
    for (int i = 0; i < k; ++i) {
      world_->step(h);
      note(world_->last_overlap(), model, s);
    }
    own_steps_ += k;
    world_->read_tablets(s);
    for (int i = 0; i < n_steps; ++i) {
      s.time += model.dt;
      s.drum_angle += model.omega * model.dt;
    }
    s.step += n_steps;
    check_state(model, s);
  }

  double max_overlap_ratio() const override { return max_overlap_; }
  std::int64_t own_steps() const override { return own_steps_; }

 private:
  // Refuses a Bullet step in which the fastest expected tablet moves more than its radius
  // (docs/bullet.md: at 1/240 s the bed of 4 mm tablets turns to mush), and one so short that
  // a step of the run takes more than kMaxStepsPerStep of them (1e-12 s would run for days).
  static constexpr double kMaxStepsPerStep = 1e4;
  void check_settings(const Model& model) const override {
    const double g = norm(model.gravity);
    const double v = model.drum_enabled ? std::sqrt(4 * g * model.drum_radius) +
                                              std::abs(model.omega) * model.drum_radius
                                        : 1.0;
    const double limit = model.r_min / v;
    if (!(model.dt / def_.dt <= kMaxStepsPerStep)) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "backend.bullet.dt = %g s is too short: %.3g Bullet steps for each %.3g s step "
                    "of the run (at most %.0f). Use backend.bullet.dt >= %.3g s.",
                    def_.dt, model.dt / def_.dt, model.dt, kMaxStepsPerStep,
                    model.dt / kMaxStepsPerStep);
      throw InputError(buf, "backend.bullet.dt");
    }
    if (def_.dt > limit) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "backend.bullet.dt = %g s is too long: a tablet at %.2f m/s would move more "
                    "than its radius (%.3g m) per step. Use backend.bullet.dt <= %.3g s.",
                    def_.dt, v, model.r_min, limit);
      throw InputError(buf, "backend.bullet.dt");
    }
  }

  void note(const bullet::OverlapReport& r, const Model& model, const State& s) {
    max_overlap_ = std::max(max_overlap_, r.ratio);
    if (r.ratio <= model.max_overlap) return;
    const std::string who =
        r.tablet_j >= 0
            ? "tablets " + std::to_string(s.id[r.tablet_i]) + " and " +
                  std::to_string(s.id[r.tablet_j])
            : "tablet " + std::to_string(s.id[r.tablet_i]) + " and a wall";
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "bullet: unstable near t = %.6f s: %s overlap by %.3g %% of the radius (limit "
                  "contact.max_overlap = %.3g %%). Try backend.bullet.dt = %.3g s.",
                  t0_ + world_->time(), who.c_str(), 100 * r.ratio, 100 * model.max_overlap,
                  0.5 * def_.dt);
    throw RunError(buf);
  }

  // Same guard as the DEM kernel: non-finite values or a centre outside the drum.
  void check_state(const Model& model, const State& s) const {
    for (int i = 0; i < model.n; ++i) {
      const Vec3 x = s.position(i), v = s.velocity(i);
      const bool finite = std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z) &&
                          std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
      const DrumExit exit = drum_exit(model, x.x, x.y, x.z);
      if (finite && exit == DrumExit::kInside) continue;
      if (finite && exit == DrumExit::kOpenEnd)
        throw RunError("bullet: " + fell_out_message(model, s.id[i], s.time, x.z));
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "bullet: unstable at step %lld (t = %.6f s): tablet %d %s (x = %.4g %.4g "
                    "%.4g m). Try backend.bullet.dt = %.3g s.",
                    static_cast<long long>(s.step), s.time, s.id[i],
                    finite ? "left the drum" : "has a non-finite position or velocity", x.x, x.y,
                    x.z, 0.5 * def_.dt);
      throw RunError(buf);
    }
  }

  BulletDef def_;
  std::unique_ptr<bullet::World> world_;
  std::int64_t own_steps_ = 0;  // Bullet steps since init
  double max_overlap_ = 0;
  double t0_ = 0;  // state time at init [s]
};

}  // namespace

std::unique_ptr<Backend> make_bullet_backend(const BackendOptions& options) {
  return std::make_unique<BulletBackend>(options);
}

}  // namespace drumsim
