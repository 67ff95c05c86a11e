// Single-contact checks of the Bullet backend against the analytic answers, at two Bullet steps.
// Bullet applies restitution as one velocity impulse, so these hold to rounding, not to a
// contact-model tolerance; the tolerances below leave room for gravity acting during the step.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "backends/backend.h"
#include "core/error.h"

namespace drumsim {
namespace {

constexpr double kR = 0.002;  // tablet radius [m]

struct Rig {
  Model model;
  State state;
  std::unique_ptr<Backend> backend;
};

// Tablets of radius kR without a drum; Bullet steps exactly once per call (model.dt = dt).
Rig make_rig(Scene scene, double dt, const std::vector<Vec3>& pos, const std::vector<Vec3>& vel,
             const std::vector<Vec3>& spin = {}) {
  scene.drum.enabled = false;
  scene.bullet.dt = dt;
  TabletSet t;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    t.id.push_back(static_cast<int>(k));
    t.radius.push_back(kR);
    for (double c : {pos[k].x, pos[k].y, pos[k].z}) t.pos.push_back(c);
    for (double c : {vel[k].x, vel[k].y, vel[k].z}) t.vel.push_back(c);
    const Vec3 w = k < spin.size() ? spin[k] : Vec3{};
    for (double c : {w.x, w.y, w.z}) t.omega.push_back(c);
  }
  Rig rig;
  rig.model = compile_model(scene, t.radius, dt);
  rig.state = make_state(t);
  BackendOptions opts;
  opts.bullet = scene.bullet;
  rig.backend = make_backend("bullet", opts);
  rig.backend->init(rig.model, rig.state);
  return rig;
}

Scene floor_scene(double e_tablet, double e_wall) {
  Scene s;
  s.planes = {PlaneDef{Vec3{}, Vec3{0, 1, 0}}};
  s.tablet_material.restitution = e_tablet;
  s.wall_material.restitution = e_wall;
  return s;
}

// Apex gap of the first rebound of a tablet released h0 above the floor.
double rebound_ratio(const Scene& scene, double dt, double h0) {
  Rig rig = make_rig(scene, dt, {{0, kR + h0, 0}}, {{}});
  bool bounced = false;
  double apex = 0;
  for (int k = 0; k < 100000; ++k) {
    rig.backend->step(rig.model, rig.state, 1);
    const double vy = rig.state.vel[1], gap = rig.state.pos[1] - kR;
    if (!bounced) {
      bounced = vy > 0;
      continue;
    }
    apex = std::max(apex, gap);
    if (vy <= 0) break;
  }
  return apex / h0;
}

class DropTest : public ::testing::TestWithParam<std::tuple<double, double>> {};

// h1 / h0 = e_wall^2 (drop from 10 mm: impact 0.44 m/s), within 0.3 % at dt = 1e-4 and 2 % at
// 1e-3: the bounce itself is exact, the symplectic-Euler flight shifts each apex by about
// v dt / 2 (measured 0.05 % and 1.1 %).
TEST_P(DropTest, ReboundHeightIsESquared) {
  const auto [e, dt] = GetParam();
  const double ratio = rebound_ratio(floor_scene(0.5, e), dt, 0.010);
  const double tol = dt < 5e-4 ? 0.003 : 0.02;
  EXPECT_NEAR(ratio, e * e, tol * e * e) << "e = " << e << ", dt = " << dt;
}

INSTANTIATE_TEST_SUITE_P(BulletBounce, DropTest,
                         ::testing::Combine(::testing::Values(0.5, 0.9),
                                            ::testing::Values(1e-4, 1e-3)));

// Bullet's own restitution threshold (0.2 m/s by default) would make every impact slower than
// that perfectly plastic, and in a drum most are (contact-model.md's Bullet pitfall): ours is
// 5 |g| dt (4.9 mm/s at dt = 1e-4 s, 49 mm/s at 1e-3 s). A drop from 1 mm hits at 0.14 m/s:
// the speed after the bounce over the speed before is e, to e (|g| dt / v + 0.5 %) (the bounce
// step adds |g| dt before the impulse). With Bullet's threshold it would be ~0.
TEST(BulletBounce, SlowDropStillRebounds) {
  const double g = 9.81;
  for (double e : {0.5, 0.9})
    for (double dt : {1e-4, 1e-3}) {
      Rig rig = make_rig(floor_scene(0.5, e), dt, {{0, kR + 0.001, 0}}, {{}});
      double before = 0, after = 0;
      for (int k = 0; k < 100000 && after <= 0; ++k) {
        const double vy = rig.state.vel[1];
        rig.backend->step(rig.model, rig.state, 1);
        if (rig.state.vel[1] > 0) before = vy, after = rig.state.vel[1];
      }
      ASSERT_LT(before, -0.12);  // 0.14 m/s less the last step's g dt
      EXPECT_NEAR(after / -before, e, e * (g * dt / -before + 0.005)) << "e = " << e << ", dt = " << dt;
    }
}

// Head-on pair at 0.4 and at 0.1 m/s (below Bullet's default restitution threshold):
// separation / approach speed = e_tablet within 0.5 %; the wall's e must not leak into
// tablet-tablet contacts.
TEST(BulletBounce, HeadOnPairRestitution) {
  for (double v : {0.4, 0.1})
    for (double e : {0.3, 0.7, 0.9}) {
      Scene s;
      s.world.gravity = Vec3{};
      s.tablet_material.restitution = e;
      s.wall_material.restitution = 1.0;
      const double x0 = 1.2 * kR;
      Rig rig = make_rig(s, 1e-4, {{-x0, 0, 0}, {x0, 0, 0}}, {{v / 2, 0, 0}, {-v / 2, 0, 0}});
      for (int k = 0; k < 200 * 0.4 / v; ++k) rig.backend->step(rig.model, rig.state, 1);
      const double separation = rig.state.vel[3] - rig.state.vel[0];
      EXPECT_NEAR(separation / v, e, 0.005 * e) << "e = " << e << ", v = " << v;
    }
}

// A tablet launched sliding (no spin) on a plane of friction mu: rolling starts at
// t* = 2 v0 / (7 mu g) at speed 5 v0 / 7. With the tablet's mu = 0.1 and the wall's 0.3, t* must
// follow the wall's value (Bullet's default would use the product 0.03).
TEST(BulletBounce, SlidingTabletStartsRollingWithWallFriction) {
  Scene s = floor_scene(0.5, 0.5);
  s.tablet_material.friction = 0.1;
  s.wall_material.friction = 0.3;
  const double v0 = 0.5, mu = 0.3, g = 9.81;
  Rig rig = make_rig(s, 1e-4, {{0, kR * (1 - 1e-7), 0}}, {{v0, 0, 0}});
  double t_roll = -1;
  for (int k = 0; k < 5000 && t_roll < 0; ++k) {
    rig.backend->step(rig.model, rig.state, 1);
    const double slip = rig.state.vel[0] + rig.state.omega[2] * kR;  // contact point velocity
    if (std::abs(slip) < 1e-3 * v0) t_roll = rig.state.time;
  }
  const double t_star = 2 * v0 / (7 * mu * g);
  EXPECT_NEAR(t_roll, t_star, 0.03 * t_star);
  EXPECT_NEAR(rig.state.vel[0], 5.0 / 7.0 * v0, 0.01 * v0);
}

// A Bullet step in which a falling tablet would move more than its radius is refused.
TEST(BulletBackend, RefusesTooLongStep) {
  Scene s;  // the default 60 mm drum
  s.bullet.dt = 1.0 / 240;
  TabletSet t;
  t.id = {0};
  t.radius = {kR};
  t.pos = {0, -0.02, 0};
  t.vel = t.omega = {0, 0, 0};
  const Model m = compile_model(s, t.radius, 1e-4);
  BackendOptions opts;
  opts.bullet = s.bullet;
  auto b = make_backend("bullet", opts);
  try {
    b->init(m, make_state(t));
    ADD_FAILURE() << "a step of 1/240 s was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("backend.bullet.dt = 0.00416667 s is too long"),
              std::string::npos)
        << e.what();
  }
  // The control: the default step (5e-4 s) is accepted for the same tablet.
  s.bullet.dt = 5e-4;
  opts.bullet = s.bullet;
  auto ok = make_backend("bullet", opts);
  EXPECT_NO_THROW(ok->init(compile_model(s, t.radius, 1e-4), make_state(t)));
}

}  // namespace
}  // namespace drumsim
