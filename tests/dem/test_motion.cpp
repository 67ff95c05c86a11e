// Analytic checks of motion: free fall, sliding to rolling, energy, co-rotation with the drum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/blob.h"
#include "core/error.h"
#include "dem_fixture.h"

namespace drumsim::test {
namespace {

constexpr double kR = 0.002;

// Free fall: x(t) = x0 + v0 t + g t^2 / 2 (velocity Verlet is exact for constant force).
// Tolerance: round-off only, 1e-10 m and 1e-10 m/s after 1 s (1e4-3e4 steps), at two dt.
TEST(Motion, FreeFallIsExact) {
  for (double dt : {1e-4, 3e-5}) {
    Scene s = bare_scene(0.9, 0.3);
    s.world.gravity = {0, -9.81, 0};
    Sim sim(s, tablets({{0, 0, 0}}, {{0.1, 0.2, 0}}, kR), dt);
    const int n = static_cast<int>(std::lround(1.0 / dt));
    sim.step(n);
    const double t = n * dt;
    EXPECT_NEAR(sim.x(0).x, 0.1 * t, 1e-10);
    EXPECT_NEAR(sim.x(0).y, 0.2 * t - 0.5 * 9.81 * t * t, 1e-10);
    EXPECT_NEAR(sim.v(0).y, 0.2 - 9.81 * t, 1e-10);
  }
}

// A free tablet spinning at constant w about a fixed axis a turns by theta about a:
// q = (cos theta/2, sin theta/2 a). The first-order update q += dt/2 (0, w) q turns by exactly
// 2 atan(|w| dt / 2) per step (its normalisation only rescales q), i.e. theta = |w| t (1 - (|w|
// dt)^2 / 12 + ...). Tolerance 1e-9 per component against that discrete angle after 0.3 s at
// 80 rad/s (3000 steps; round-off only), and the discrete angle is within 1e-5 relative of
// |w| t. The caller always receives unit quaternions (1e-14), and splitting the steps over calls
// of odd lengths (the backend renormalises on every 16th step by step number) gives
// bit-identical orientations.
TEST(Motion, SpinTurnsTheOrientationAtOmegaAndStaysUnit) {
  Scene s = bare_scene(0.9, 0.3);
  TabletSet t = tablets({{0, 0, 0}}, {{0, 0, 0}}, kR);
  const Vec3 axis = normalized(Vec3{1, 2, 2});
  const double w = 80, dt = 1e-4;
  (axis * w).store(t.omega.data());
  Sim whole(s, t, dt), pieces(s, t, dt);
  whole.step(3000);
  for (int done = 0, len = 7; done < 3000; done += len, len = len * 3 % 41 + 1)
    pieces.step(std::min(len, 3000 - done));
  const double theta = 3000 * 2 * std::atan(w * dt / 2);
  const double* q = whole.state.quat.data();
  // The simulated angle (from the quaternion, modulo 4 pi) is |w| t to second order: the
  // first-order update's lag |w| t (|w| dt)^2 / 12 = 1.3e-4 rad here, to 1e-7 rad.
  const double along = q[1] * axis.x + q[2] * axis.y + q[3] * axis.z;  // sin(turned / 2)
  double turned = 2 * std::atan2(along, q[0]);
  if (turned < 0) turned += 4 * M_PI;
  const double expected = w * 0.3 * (1 - w * dt * w * dt / 12);
  EXPECT_NEAR(turned, std::fmod(expected, 4 * M_PI), 1e-7);
  EXPECT_NEAR(q[0], std::cos(theta / 2), 1e-9);
  EXPECT_NEAR(q[1], std::sin(theta / 2) * axis.x, 1e-9);
  EXPECT_NEAR(q[2], std::sin(theta / 2) * axis.y, 1e-9);
  EXPECT_NEAR(q[3], std::sin(theta / 2) * axis.z, 1e-9);
  EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-14);
  for (int d = 0; d < 4; ++d) EXPECT_EQ(q[d], pieces.state.quat[d]) << d;
}

// A sphere launched sliding (no spin) on a plane with friction mu: kinetic friction decelerates
// it at mu g and spins it up at (5/2) mu g / R until v = R w. Rolling starts at
// t* = 2 v0 / (7 mu g) with speed 5 v0 / 7, after s* = 12 v0^2 / (49 mu g).
// Tolerances: speed 0.5 %, t* and s* 2 % (the tangential spring rounds off the transition),
// at two dt.
TEST(Motion, SlidingTurnsToRollingAtFiveSevenths) {
  const double mu = 0.3, g = 9.81, v0 = 0.2;
  for (double dt : {5e-5, 2.5e-5}) {
    Scene s = bare_scene(0.9, mu);
    s.world.gravity = {0, -g, 0};
    s.planes.push_back({{0, 0, 0}, {0, 1, 0}});
    // Start at the static Hertz overlap m g = 4/3 E* sqrt(R) delta^{3/2}, so it does not bounce.
    const double m = mass_of(s, kR);
    const PairLaw law = make_pair_law(s.tablet_material, s.wall_material, 0.9, mu);
    const double delta0 = std::pow(m * g / (4.0 / 3.0 * law.e_star * std::sqrt(kR)), 2.0 / 3.0);
    Sim sim(s, tablets({{0, kR - delta0, 0}}, {{v0, 0, 0}}, kR), dt);
    const double t_star = 2 * v0 / (7 * mu * g);
    const double s_star = 12 * v0 * v0 / (49 * mu * g);
    double t_roll = -1, x_roll = 0;
    while (sim.state.time < 3 * t_star) {
      sim.step();
      const double slip = sim.v(0).x + sim.w(0).z * kR;  // contact point speed (w_z < 0 rolls)
      if (t_roll < 0 && slip < 1e-3 * v0) {
        t_roll = sim.state.time;
        x_roll = sim.x(0).x;
      }
    }
    EXPECT_NEAR(sim.v(0).x, 5.0 / 7.0 * v0, 0.005 * 5.0 / 7.0 * v0) << "dt=" << dt;
    EXPECT_NEAR(t_roll, t_star, 0.02 * t_star) << "dt=" << dt;
    EXPECT_NEAR(x_roll, s_star, 0.02 * s_star) << "dt=" << dt;
  }
}

// e = 1, mu = 0: kinetic + Hertz elastic energy (2/5 k_n delta^{5/2} per contact) of spheres in a
// closed box is conserved. Tolerance: relative drift < 1e-3 over 1e4 steps, at two dt.
double box_energy(const Sim& sim, double half) {
  const Model& m = sim.model;
  double e = 0;
  const PairLaw& tt = m.tablet_tablet;
  const PairLaw& tw = m.tablet_wall;
  for (int i = 0; i < m.n; ++i) {
    e += 0.5 * m.mass[i] * dot(sim.v(i), sim.v(i));
    const Vec3 x = sim.x(i);
    for (double c : {x.x, x.y, x.z})
      for (double d : {c + half - kR, half - c - kR})  // gap to both walls of this axis
        if (d < 0) e += 0.4 * 4.0 / 3.0 * tw.e_star * std::sqrt(kR) * std::pow(-d, 2.5);
    for (int j = i + 1; j < m.n; ++j) {
      const double delta = 2 * kR - norm(sim.x(j) - x);
      if (delta > 0) e += 0.4 * 4.0 / 3.0 * tt.e_star * std::sqrt(0.5 * kR) * std::pow(delta, 2.5);
    }
  }
  return e;
}

TEST(Motion, EnergyIsConservedWithoutDampingOrFriction) {
  const double half = 0.012;
  for (double dt : {2e-5, 1e-5}) {
    Scene s = bare_scene(1.0, 0.0);
    for (int a = 0; a < 3; ++a)
      for (double sign : {-1.0, 1.0}) {
        Vec3 n;
        (a == 0 ? n.x : a == 1 ? n.y : n.z) = -sign;  // normal points inward
        s.planes.push_back({n * -half, n});
      }
    // 27 tablets on a lattice with pseudo-random velocities (~0.3 m/s).
    std::vector<Vec3> pos, vel;
    unsigned seed = 12345;
    auto rnd = [&seed] { seed = seed * 1103515245u + 12345u; return ((seed >> 8) % 2001) / 1000.0 - 1; };
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) {
          pos.push_back({(i - 1) * 0.007, (j - 1) * 0.007, (k - 1) * 0.007});
          vel.push_back(Vec3{rnd(), rnd(), rnd()} * 0.3);
        }
    Sim sim(s, tablets(pos, vel, kR), dt);
    const double e0 = box_energy(sim, half);
    sim.step(10000);
    EXPECT_NEAR(box_energy(sim, half), e0, 1e-3 * e0) << "dt=" << dt;
  }
}

// A tablet co-rotating with the drum (no gravity) keeps turning with it: over one revolution
// its angle about the axis advances with the drum to 1 % and it stays on the wall.
TEST(Motion, TabletCoRotatesWithTheDrum) {
  for (double dt : {1e-4, 5e-5}) {
    Scene s = bare_scene(0.9, 0.3);
    s.drum.enabled = true;
    s.drum.rpm = 50;
    const double omega = 50 * 2 * std::numbers::pi / 60;
    const double rho = 0.03 - kR;
    TabletSet t = tablets({{rho, 0, 0}}, {{0, omega * rho, 0}}, kR);
    t.omega[2] = omega;
    Sim sim(s, t, dt);
    const double period = 2 * std::numbers::pi / omega;
    double angle = 0, prev = 0;
    const int n = static_cast<int>(std::lround(period / dt));
    for (int k = 0; k < n; ++k) {
      sim.step();
      const double a = std::atan2(sim.x(0).y, sim.x(0).x);
      double d = a - prev;
      if (d < -std::numbers::pi) d += 2 * std::numbers::pi;
      angle += d;
      prev = a;
    }
    EXPECT_NEAR(angle, omega * n * dt, 0.01 * 2 * std::numbers::pi) << "dt=" << dt;
    EXPECT_NEAR(std::hypot(sim.x(0).x, sim.x(0).y), rho, 0.05 * kR);
    EXPECT_NEAR(sim.w(0).z, omega, 0.01 * omega);
  }
}

// Oblique impact on a wall with mu large enough to stick (Chung & Ooi 2011, test 6 style):
// the tangential impulse cannot exceed mu times the normal impulse, and with sliding
// throughout (small incidence angle to the wall normal tan > 7/2 mu (1+e)... ) the exit
// tangential speed is v_t - mu (1 + e) v_n. Tolerance 1 % of the change mu (1 + e) v_n (1 % of
// v_t let a friction impulse 25 % off pass), and of the spin.
TEST(Motion, ObliqueSlidingImpactObeysCoulomb) {
  const double mu = 0.1, e = 0.9;
  const double vn = 0.2, vt = 1.0;  // tan(theta) = 5 >> 7/2 mu (1 + e) = 0.67: gross sliding
  for (double spc : {40.0, 80.0}) {
    Scene s = bare_scene(e, mu);
    s.planes.push_back({{0, 0, 0}, {0, 1, 0}});
    const double m = mass_of(s, kR);
    const PairLaw law = make_pair_law(s.tablet_material, s.wall_material, e, mu);
    const double dt = hertz_contact_time(m, kR, law.e_star, vn) / spc;
    Sim sim(s, tablets({{0, kR + vn * dt, 0}}, {{vt, -vn, 0}}, kR), dt);
    for (int k = 0; k < 100000 && !(sim.x(0).y > kR && sim.v(0).y > 0); ++k) sim.step();
    EXPECT_NEAR(sim.v(0).y, e * vn, 0.005 * e * vn);
    const double vt_out = vt - mu * (1 + e) * vn;
    EXPECT_NEAR(sim.v(0).x, vt_out, 0.01 * (vt - vt_out)) << "steps/contact=" << spc;
    // Spin from the friction impulse: w = -(5/2) mu (1 + e) vn / R.
    const double w_out = -2.5 * mu * (1 + e) * vn / kR;
    EXPECT_NEAR(sim.w(0).z, w_out, 0.01 * std::abs(w_out));
  }
}

}  // namespace
}  // namespace drumsim::test

namespace drumsim::test {
namespace {

// The tablet of the next two tests: see the first.
struct StickingTablet {
  static constexpr double kG = 9.81, kV0 = 1e-4, kDt = 1e-5;
  Scene scene;
  PairLaw law;
  double period = 0;  // undamped
  double delta0 = 0, kt = 0;
  TabletSet start;
  explicit StickingTablet(double e = 1.0) : scene(bare_scene(e, 1.0)) {
    scene.world.gravity = {0, -kG, 0};
    scene.planes.push_back({{0, 0, 0}, {0, 1, 0}});
    const double m = mass_of(scene, kR);
    law = make_pair_law(scene.tablet_material, scene.wall_material, e, 1.0);
    delta0 = std::pow(m * kG / (4.0 / 3.0 * law.e_star * std::sqrt(kR)), 2.0 / 3.0);
    kt = 8 * law.g_star * std::sqrt(kR * delta0);
    period = 2 * std::numbers::pi / std::sqrt(7 * kt / (2 * m));
    start = tablets({{0, kR - delta0, 0}}, {{kV0, 0, 0}}, kR);
  }
};

// The Mindlin tangential spring in the sticking regime, which the sliding tests cannot see (a
// factor 2 in k_t passed them all; 2026-12-16 physics review). A tablet resting on a plane at
// its static Hertz overlap, nudged sideways at v0 = 0.1 mm/s without spin, with e = 1 (no
// dashpot) and mu = 1 (the spring force, ~3e-6 N, stays far below mu m g): the contact point
// oscillates on the spring k_t = 8 G* sqrt(R delta) with effective mass 2m/7 (1/m + R^2/I),
// omega^2 = 7 k_t / (2 m), and the centre's speed swings between v0 and 3/7 v0 about 5/7 v0.
// Period from successive upward crossings of 5/7 v0, to 0.5 %; the swing to 1 %.
TEST(Springs, StickingTabletOscillatesWithTheMindlinStiffness) {
  const StickingTablet st;
  const double v0 = st.kV0, dt = st.kDt, period = st.period;
  Sim sim(st.scene, st.start, dt);
  std::vector<double> ups;
  double v_min = v0, v_max = 0, prev = sim.v(0).x;
  while (sim.state.time < 5.5 * period) {
    sim.step();
    const double v = sim.v(0).x, mid = 5.0 / 7.0 * v0;
    if (prev < mid && v >= mid)  // interpolated crossing time
      ups.push_back(sim.state.time - dt * (v - mid) / (v - prev));
    v_min = std::min(v_min, v), v_max = std::max(v_max, v);
    prev = v;
  }
  ASSERT_GE(ups.size(), 4u);
  const double measured = (ups.back() - ups.front()) / static_cast<double>(ups.size() - 1);
  EXPECT_NEAR(measured, period, 0.005 * period);
  EXPECT_NEAR(v_max, v0, 0.01 * v0);
  EXPECT_NEAR(v_min, 3.0 / 7.0 * v0, 0.01 * v0);
}

// The tangential dashpot, which the tests above cannot see (e = 1 there, and a sliding contact
// feels only the Coulomb limit). The sticking tablet with e = 0.9 and 0.7: the contact point is
// a damped oscillator, mass 2m/7, stiffness k_t, damping eta_t, so the centre's speed swings about
// 5/7 v0 with an amplitude that falls by exp(-2 pi zeta / sqrt(1 - zeta^2)) per period, zeta =
// eta_t / (2 sqrt(k_t 2m/7)). Hertz-Mindlin (the default): eta_t = 2 sqrt(5/6) (alpha*/sqrt 5)
// sqrt(m k_t), zeta = alpha* sqrt(7/12); Tsuji's option: eta_t = eta_n = alpha* sqrt(m k_n)
// delta^(1/4), k_n = 4/3 E* sqrt(R), zeta = (alpha*/2) sqrt(7 k_n sqrt(delta) / (2 k_t)).
// alpha* is the law's (calibrated to e, tested above). Measured from successive speed maxima
// (the mean of the ratios of 4 periods), to 2 % of the decrement 2 pi zeta / sqrt(1 - zeta^2),
// and the damped period (successive maxima) to 0.5 %, at dt = 1e-5 and 5e-6 s.
TEST(Springs, TheTangentialDashpotDampsTheStickingTablet) {
  for (TangentialDamping mode : {TangentialDamping::kHertzMindlin, TangentialDamping::kTsuji})
    for (double e : {0.9, 0.7})
      for (double dt : {1e-5, 5e-6}) {
        StickingTablet st(e);
        st.scene.contact.tangential_damping = mode;
        const double a = st.law.alpha_star;
        const double kn_d = 4.0 / 3.0 * st.law.e_star * std::sqrt(kR * st.delta0);
        const double zeta = mode == TangentialDamping::kHertzMindlin
                                ? a * std::sqrt(7.0 / 12.0)
                                : 0.5 * a * std::sqrt(7.0 * kn_d / (2.0 * st.kt));
        const double decrement = 2 * std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta);
        const double period = st.period / std::sqrt(1 - zeta * zeta);
        const char* name = mode == TangentialDamping::kHertzMindlin ? "hertz-mindlin" : "tsuji";
        Sim sim(st.scene, st.start, dt);
        // Maxima of the centre's speed (parabolic vertex through three samples).
        std::vector<double> peak_t, peak_a;
        double v2 = sim.v(0).x, v1 = v2, t1 = 0;
        while (sim.state.time < 5.2 * period && peak_t.size() < 5) {
          sim.step();
          const double v = sim.v(0).x;
          if (sim.state.time > 2 * dt && v1 > v2 && v1 >= v) {
            const double c = 0.5 * (v2 - v) / (v2 - 2 * v1 + v);
            peak_t.push_back(t1 + c * dt);
            peak_a.push_back(v1 - 0.125 * (v2 - v) * (v2 - v) / (v2 - 2 * v1 + v) - 5.0 / 7.0 * st.kV0);
          }
          v2 = v1, v1 = v, t1 = sim.state.time;
        }
        ASSERT_EQ(peak_t.size(), 5u) << name << " e=" << e;
        double log_ratio = 0;
        for (int k = 0; k < 4; ++k) log_ratio += std::log(peak_a[k] / peak_a[k + 1]) / 4;
        EXPECT_NEAR(log_ratio, decrement, 0.02 * decrement) << name << " e=" << e << " dt=" << dt;
        EXPECT_NEAR((peak_t[4] - peak_t[0]) / 4, period, 0.005 * period)
            << name << " e=" << e << " dt=" << dt;
      }
}

// The wall springs survive a hand-over to a new backend (contact_history, then
// set_contact_history after init): the sticking tablet above, handed over where it crosses its
// mean speed 5/7 v0 upwards — its spring then at full stretch, the contact point at rest —
// swings on between v0 and 3/7 v0 (to 1 %). Handed over without them, the spring starts at
// zero and the tablet just rolls on at 5/7 v0: its swing falls below 2 % of v0.
TEST(Springs, AHandedOverTabletKeepsItsWallSpring) {
  const StickingTablet st;
  const double v0 = st.kV0, mid = 5.0 / 7.0 * v0;
  for (bool carry : {true, false}) {
    Sim sim(st.scene, st.start, st.kDt);
    // Past half a period, on to the next upward crossing of the mean speed.
    double prev = sim.v(0).x;
    while (sim.state.time < 0.5 * st.period || !(prev < mid && sim.v(0).x >= mid)) {
      prev = sim.v(0).x;
      sim.step();
    }
    const ContactHistory h = sim.backend->contact_history();
    ASSERT_EQ(h.walls, sim.model.wall_count());
    ASSERT_EQ(h.wall_springs.size(), 3u * h.walls);
    EXPECT_GT(std::abs(h.wall_springs[3 * 3]), 0.0);  // the plane's slot, stretched along x
    auto next = make_backend("dem", BackendOptions{});
    next->init(sim.model, sim.state);
    if (carry) next->set_contact_history(h);
    double v_min = v0, v_max = 0;
    for (const double end = sim.state.time + 1.5 * st.period; sim.state.time < end;) {
      next->step(sim.model, sim.state, 1);
      v_min = std::min(v_min, sim.v(0).x), v_max = std::max(v_max, sim.v(0).x);
    }
    if (carry) {
      EXPECT_NEAR(v_max, v0, 0.01 * v0);
      EXPECT_NEAR(v_min, 3.0 / 7.0 * v0, 0.01 * v0);
    } else {
      EXPECT_LT(v_max - v_min, 0.02 * v0);
    }
  }
}

// The end walls move with the drum when rotating (velocity Omega z x c at the contact point,
// Omega about +z) and not at all when stationary; no test saw a sign or mode error there. A
// tablet at rest at x0 = 10 mm, pressed 10 um into the low end wall (e = 1, no gravity), is
// pushed off along +z; the wall slides past its contact point at Omega x0 = 63 mm/s in +y,
// far faster than friction can follow (mu dv_z ~ 1 mm/s), so the contact slides throughout and
// the friction impulse is mu times the normal one: v_y = mu |v_z| after separation, to 1 %.
// Stationary end walls: v_y stays 0.
TEST(Walls, RotatingEndWallsDragTheTabletAlongTheirVelocity) {
  for (EndWalls mode : {EndWalls::kRotating, EndWalls::kStationary}) {
    Scene s = bare_scene(1.0, 0.3);
    s.drum.enabled = true;
    s.drum.rpm = 60;
    s.drum.end_walls = mode;
    const double h = 0.5 * s.drum.length, x0 = 0.01, overlap = 1e-5;
    Sim sim(s, tablets({{x0, 0, -h + kR - overlap}}, {{0, 0, 0}}, kR), 1e-6);
    while (sim.x(0).z - kR < -h + 1e-7 && sim.state.time < 0.1) sim.step();
    sim.step(10);  // clear of the wall
    const Vec3 v = sim.v(0);
    ASSERT_GT(v.z, 0.0);
    if (mode == EndWalls::kRotating) {
      EXPECT_NEAR(v.y, 0.3 * v.z, 0.01 * 0.3 * v.z);
    } else {
      EXPECT_EQ(v.y, 0.0);
    }
  }
}

// init() computes the forces of the initial state for the first half kick; it used to run the
// contact law at the step's dt, which integrates the slip: every touching contact's spring
// started a step ahead (v_s dt), before the first step added its own. A tablet pressed 5 % of
// its radius into a plane, slipping at 1 mm/s (sticking: the dashpot force is far below the
// Coulomb limit, which would set the spring): the springs after init are those given (zero for
// a new contact), read back from the backend's checkpoint blob (save(): max overlap, order,
// orientations, force, torque, wall springs, ...).
TEST(Springs, InitDoesNotAdvanceTheTangentialSprings) {
  Scene s = bare_scene(0.9, 0.3);
  s.planes.push_back({{0, 0, 0}, {0, 1, 0}});
  const double r = 0.002, overlap = 1e-4, v = 1e-3, dt = 1e-5;
  Sim sim(s, tablets({{0, r - overlap, 0}}, {{v, 0, 0}}, r), dt);
  BlobWriter w;
  sim.backend->save(w);
  BlobReader in(w.bytes().data(), w.bytes().size(), "dem blob");
  in.get<double>();
  std::vector<int> order;
  in.get_vector(order);
  std::vector<double> quat, force, torque, wall_springs;
  in.get_vector(quat);
  in.get_vector(force);
  in.get_vector(torque);
  in.get_vector(wall_springs);
  ASSERT_EQ(wall_springs.size(), 3u * sim.model.wall_count());
  for (double c : wall_springs) EXPECT_EQ(c, 0.0);
  EXPECT_LT(force[0], 0.0);  // the dashpot alone resists the slip at first
  // The first step does integrate it: v dt, within 1 %.
  sim.step(1);
  BlobWriter w1;
  sim.backend->save(w1);
  BlobReader in1(w1.bytes().data(), w1.bytes().size(), "dem blob");
  in1.get<double>();
  in1.get_vector(order);
  in1.get_vector(quat);
  in1.get_vector(force);
  in1.get_vector(torque);
  in1.get_vector(wall_springs);
  const double plane_slot = 3 * 3;  // slots 0-2: cylinder and end walls; 3: the plane
  EXPECT_NEAR(wall_springs[plane_slot], v * dt, 0.01 * v * dt);
}

}  // namespace
}  // namespace drumsim::test

namespace drumsim::test {
namespace {

// drum.end_walls = "none" leaves the drum open: a tablet that passes an end has fallen out, and
// every backend's guard stops the run there, saying so (the run used to go on with the tablets
// spilling along z, exit 0: 2026-12-16 review). With end walls the same tablet bounces back.
TEST(Walls, ATabletLeavingAnOpenDrumStopsTheRun) {
  for (const char* backend : {"dem", "bullet"}) {
    if (!backend_unavailable(backend).empty()) continue;
    for (EndWalls mode : {EndWalls::kNone, EndWalls::kStationary}) {
      Scene s = bare_scene(0.9, 0.3);
      s.drum.enabled = true;
      s.bullet.dt = 1e-4;
      s.drum.end_walls = mode;
      const double h = 0.5 * s.drum.length;
      const TabletSet t = tablets({{0, 0, h - 2 * kR}}, {{0, 0, 0.5}}, kR);
      const Model model = compile_model(s, t.radius, 1e-4);
      State state = make_state(t);
      auto b = make_backend(backend, BackendOptions{});
      b->init(model, state);
      std::string error;
      try {
        for (int k = 0; k < 500; ++k) b->step(model, state, 1);  // 0.05 s: 25 mm at 0.5 m/s
      } catch (const RunError& e) {
        error = e.what();
      }
      if (mode == EndWalls::kNone) {
        EXPECT_NE(error.find("tablet 0 fell out of the drum's open end"), std::string::npos)
            << backend << ": " << error;
        EXPECT_NE(error.find("drum.end_walls = \"none\""), std::string::npos) << error;
        EXPECT_GT(state.position(0).z, h - kR) << backend;
      } else {
        EXPECT_EQ(error, "") << backend;
        EXPECT_LT(state.velocity(0).z, 0.0) << backend << ": bounced off the end wall";
      }
    }
  }
}

}  // namespace
}  // namespace drumsim::test
