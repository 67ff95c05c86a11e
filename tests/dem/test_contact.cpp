// Analytic checks of the contact law (reference/contact-model.md, "Analytic checks").
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "dem_fixture.h"

namespace drumsim::test {
namespace {

constexpr double kR = 0.002;  // 4 mm tablets

// Head-on pair at relative speed v, time step dt, entry phase phi in (0, 1]: the tablets start
// phi v dt apart, so the first step that ends in contact ends (1 - phi) v dt deep (phi = 1: contact
// begins exactly at a step's end). e_measured = v_out / v_in.
double pair_restitution_at(double e, double v, double dt, double phi,
                           double* contact_time = nullptr, double* peak_overlap = nullptr) {
  Scene s = bare_scene(e, 0.3);
  const double gap = 0.5 * phi * v * dt;
  Sim sim(s, tablets({{-kR - gap, 0, 0}, {kR + gap, 0, 0}}, {{0.5 * v, 0, 0}, {-0.5 * v, 0, 0}},
                     kR),
          dt);
  bool touched = false;
  double t_in = 0, t_out = 0, delta_max = 0, delta_prev = -gap * 2, t_prev = 0;
  for (int k = 0; k < 100000; ++k) {
    sim.step();
    const double delta = 2 * kR - (sim.x(1).x - sim.x(0).x);
    const double t = sim.state.time;
    if (delta > 0 && !touched) {
      touched = true;
      t_in = t_prev + (t - t_prev) * (-delta_prev) / (delta - delta_prev);  // linear crossing
    }
    delta_max = std::max(delta_max, delta);
    if (touched && delta <= 0) {
      t_out = t_prev + (t - t_prev) * delta_prev / (delta_prev - delta);
      break;
    }
    delta_prev = delta;
    t_prev = t;
  }
  if (contact_time) *contact_time = t_out - t_in;
  if (peak_overlap) *peak_overlap = delta_max;
  return (sim.v(1).x - sim.v(0).x) / v;
}

// Elastic Hertz contact time of a pair (m* = m/2, R* = r/2) or of a tablet on a wall (m, r).
double elastic_contact_time(bool wall, double e, double v) {
  const Scene s = bare_scene(e, 0.3);
  const double m = mass_of(s, kR);
  const PairLaw law =
      make_pair_law(s.tablet_material, wall ? s.wall_material : s.tablet_material, e, 0.3);
  return wall ? hertz_contact_time(m, kR, law.e_star, v)
              : hertz_contact_time(0.5 * m, 0.5 * kR, law.e_star, v);
}

// The same with `spc` steps per elastic Hertz contact time at v.
double pair_restitution(double e, double v, double spc, double* contact_time = nullptr,
                        double* peak_overlap = nullptr) {
  return pair_restitution_at(e, v, elastic_contact_time(false, e, v) / spc, 1.0, contact_time,
                             peak_overlap);
}

// Tablet onto a static plane at speed v (no gravity), entry phase phi as above.
double wall_restitution_at(double e, double v, double dt, double phi) {
  Scene s = bare_scene(e, 0.3);
  s.planes.push_back({{0, 0, 0}, {0, 1, 0}});
  Sim sim(s, tablets({{0, kR + phi * v * dt, 0}}, {{0, -v, 0}}, kR), dt);
  for (int k = 0; k < 100000 && !(sim.x(0).y > kR && sim.v(0).y > 0); ++k) sim.step();
  return sim.v(0).y / v;
}

// Restitution over entry phases: a contact starts anywhere within a step, and the discrete
// rebound depends on where (the Tsuji dashpot's delta^(1/4) rises steeply at first contact).
struct PhaseSpread {
  double mean = 0, worst = 0;  // relative error e_measured / e - 1: mean, largest magnitude
};
PhaseSpread over_phases(bool wall, double e, double v, double dt) {
  PhaseSpread r;
  constexpr int kPhases = 20;
  for (int k = 0; k < kPhases; ++k) {
    const double phi = (k + 0.5) / kPhases;
    const double err =
        (wall ? wall_restitution_at(e, v, dt, phi) : pair_restitution_at(e, v, dt, phi)) / e - 1;
    r.mean += err / kPhases;
    if (std::abs(err) > std::abs(r.worst)) r.worst = err;
  }
  return r;
}

class Restitution : public ::testing::TestWithParam<std::tuple<bool, double>> {};

// The Tsuji dashpot with alpha*(e) and m* gives restitution e exactly in continuous time, at any
// impact speed (contact-model.md; Antypov & Elliott 2011). The explicit integrator converges to
// it at first order in dt / t_c: averaged over the entry phase, the error at 60 steps per contact
// is half that at 30 (ratio 0.5 +- 0.1), and the Richardson extrapolation 2 e(60) - e(30) is e to
// 0.1 % (pair and plane; the pitfall of alpha with the tablet's mass instead of m* is 3 % off at
// the wall). Independence of the impact speed in a real run, where dt is fixed: at the dt that
// gives 30 steps at 1 m/s, impacts at 0.01, 0.1 and 1 m/s (30-76 steps) stay within the 30-step
// bounds below. Accuracy at 30 steps per contact (the auto time step's resolution at the scene's
// reference speed), worst over entry phases: 0.2 % at e = 0.9 (the default), 0.5 % at e = 0.7,
// 1.5 % at e = 0.5, 3.5 % at e = 0.3 (measured 0.12, 0.42, 1.27, 3.14 %; docs/dem.md).
TEST_P(Restitution, ConvergesToTheTargetAtFirstOrderAtAnySpeed) {
  const auto [wall, e] = GetParam();
  const char* kind = wall ? "wall" : "pair";
  const double bound = e >= 0.9 ? 0.002 : e >= 0.7 ? 0.005 : e >= 0.5 ? 0.015 : 0.035;
  const double v = 0.1, tc = elastic_contact_time(wall, e, v);
  const PhaseSpread at30 = over_phases(wall, e, v, tc / 30), at60 = over_phases(wall, e, v, tc / 60);
  EXPECT_NEAR(2 * at60.mean - at30.mean, 0.0, 1e-3) << kind << " e=" << e;
  if (std::abs(at30.mean) > 1e-3) {  // e = 0.9: the mean error is round-off-sized already
    EXPECT_NEAR(at60.mean / at30.mean, 0.5, 0.1) << kind << " e=" << e;
  }
  EXPECT_LE(std::abs(at30.worst), bound) << kind << " e=" << e;
  EXPECT_LE(std::abs(at60.worst), 0.6 * std::abs(at30.worst) + 1e-4) << kind << " e=" << e;
  const double dt_fixed = elastic_contact_time(wall, e, 1.0) / 30;
  for (double speed : {0.01, 0.1, 1.0}) {
    const PhaseSpread at = over_phases(wall, e, speed, dt_fixed);
    EXPECT_LE(std::abs(at.worst), bound) << kind << " e=" << e << " v=" << speed;
  }
}

INSTANTIATE_TEST_SUITE_P(AllCases, Restitution,
                         ::testing::Combine(::testing::Bool(),
                                            ::testing::Values(0.3, 0.5, 0.7, 0.9)));

// Elastic Hertz impact: t_c = 2.868 (m*^2/(R* E*^2 v))^(1/5),
// delta_max = (15 m* v^2 / (16 sqrt(R*) E*))^(2/5). Tolerance 1 %, at 50 and 100 steps.
TEST(HertzImpact, ContactTimeAndPeakOverlapMatchTheory) {
  Scene s = bare_scene(1.0, 0.3);
  const double m = mass_of(s, kR);
  const PairLaw law = make_pair_law(s.tablet_material, s.tablet_material, 1.0, 0.3);
  for (double spc : {50.0, 100.0})
    for (double v : {0.01, 0.1, 1.0}) {
      double tc = 0, dmax = 0;
      const double e = pair_restitution(1.0, v, spc, &tc, &dmax);
      EXPECT_NEAR(e, 1.0, 1e-3);
      const double tc_theory = hertz_contact_time(0.5 * m, 0.5 * kR, law.e_star, v);
      const double d_theory = hertz_peak_overlap(0.5 * m, 0.5 * kR, law.e_star, v);
      EXPECT_NEAR(tc, tc_theory, 0.01 * tc_theory) << "v=" << v << " steps=" << spc;
      EXPECT_NEAR(dmax, d_theory, 0.01 * d_theory) << "v=" << v << " steps=" << spc;
    }
}

// A wall of its own material, stiffer than the tablets and with its own e and mu (tablets
// E = 1e5 Pa, nu = 0.3, e = 0.9, mu = 0.3; walls E = 2e5 Pa, nu = 0.25): a wall is a sphere of
// infinite radius and mass (contact-model.md), so R* = r, m* = m and, from the closed form
// 1/E* = (1 - nu_t^2)/E_t + (1 - nu_w^2)/E_w (written out here, not taken from the model),
// t_c = 2.868 (m^2/(r E*^2 v))^(1/5) and delta_max = (15 m v^2/(16 sqrt(r) E*))^(2/5), within 1 %
// at 50 and 100 steps per contact, on a plane and on the drum's cylinder (radially outwards, drum
// at rest). The tablet's own E* would make t_c 11 % longer, the pair's R* = r/2 15 %, m* = m/2
// 24 % shorter.
Scene stiff_wall_scene(double wall_e, double wall_mu) {
  Scene s = bare_scene(0.9, 0.3);
  s.wall_material.youngs_modulus = 2e5;
  s.wall_material.poisson_ratio = 0.25;
  s.wall_material.restitution = wall_e;
  s.wall_material.friction = wall_mu;
  return s;
}
double tablet_wall_e_star(const Scene& s) {
  const MaterialDef& t = s.tablet_material;
  const MaterialDef& w = s.wall_material;
  return 1.0 / ((1 - t.poisson_ratio * t.poisson_ratio) / t.youngs_modulus +
                (1 - w.poisson_ratio * w.poisson_ratio) / w.youngs_modulus);
}

struct WallImpact {
  double contact_time = 0, peak_overlap = 0, restitution = 0;
};
// One tablet at speed v straight into a plane (y = 0, normal +y) or, with `drum`, outwards along
// +x into the cylinder of a 60 mm drum at rest; overlap and crossings as in pair_restitution.
WallImpact wall_impact(Scene s, bool drum, double v, double dt) {
  const double rd = 0.03;
  if (drum) {
    s.drum.enabled = true;
    s.drum.diameter = 2 * rd;
    s.drum.rpm = 0;
  } else {
    s.planes.push_back({{0, 0, 0}, {0, 1, 0}});
  }
  const double gap = 0.5 * v * dt;
  const Vec3 x0 = drum ? Vec3{rd - kR - gap, 0, 0} : Vec3{0, kR + gap, 0};
  const Vec3 v0 = drum ? Vec3{v, 0, 0} : Vec3{0, -v, 0};
  Sim sim(s, tablets({x0}, {v0}, kR), dt);
  auto overlap = [&] { return drum ? sim.x(0).x + kR - rd : kR - sim.x(0).y; };
  bool touched = false;
  double t_in = 0, t_out = 0, delta_prev = overlap(), t_prev = 0;
  WallImpact r;
  for (int k = 0; k < 100000; ++k) {
    sim.step();
    const double delta = overlap(), t = sim.state.time;
    if (delta > 0 && !touched) {
      touched = true;
      t_in = t_prev + (t - t_prev) * (-delta_prev) / (delta - delta_prev);
    }
    r.peak_overlap = std::max(r.peak_overlap, delta);
    if (touched && delta <= 0) {
      t_out = t_prev + (t - t_prev) * delta_prev / (delta_prev - delta);
      break;
    }
    delta_prev = delta;
    t_prev = t;
  }
  r.contact_time = t_out - t_in;
  r.restitution = (drum ? -sim.v(0).x : sim.v(0).y) / v;
  return r;
}

// The elastic Hertz contact time of a tablet on such a wall at speed v (R* = r, m* = m).
double own_wall_contact_time(const Scene& s, double v) {
  const double m = mass_of(s, kR), e_star = tablet_wall_e_star(s);
  return 2.868 * std::pow(m * m / (kR * e_star * e_star * v), 0.2);
}

TEST(HertzImpact, OnAWallOfItsOwnMaterialPlaneAndCylinder) {
  const Scene s = stiff_wall_scene(1.0, 0.3);
  const double m = mass_of(s, kR), e_star = tablet_wall_e_star(s);
  for (bool drum : {false, true})
    for (double v : {0.1, 1.0}) {
      const double tc = own_wall_contact_time(s, v);
      const double dmax = std::pow(15 * m * v * v / (16 * std::sqrt(kR) * e_star), 0.4);
      for (double spc : {50.0, 100.0}) {
        const WallImpact r = wall_impact(s, drum, v, tc / spc);
        EXPECT_NEAR(r.contact_time, tc, 0.01 * tc) << (drum ? "cylinder" : "plane") << " v=" << v;
        EXPECT_NEAR(r.peak_overlap, dmax, 0.01 * dmax) << (drum ? "cylinder" : "plane") << " v=" << v;
        EXPECT_NEAR(r.restitution, 1.0, 1e-3);
      }
    }
}

// The wall's own e (0.5, the tablets' 0.9): rebound e within 0.5 % on the plane and the
// cylinder, at 0.1 and 1 m/s, at 100 steps per contact (contact starting mid-step: the phase
// error at e = 0.5 is -0.25 % there; see Restitution below).
TEST(Restitution, AWallOfItsOwnMaterialGivesTheWallsE) {
  const Scene s = stiff_wall_scene(0.5, 0.3);
  for (bool drum : {false, true})
    for (double v : {0.1, 1.0}) {
      EXPECT_NEAR(wall_impact(s, drum, v, own_wall_contact_time(s, v) / 100).restitution, 0.5,
                  0.005 * 0.5)
          << (drum ? "cylinder" : "plane") << " v=" << v;
    }
}

// No attraction: while separating, the normal force never pulls (clamped at zero), so the
// tablets are never decelerated in the separating phase below e = 0.3's exit speed.
TEST(HertzImpact, NoAttractionWhileSeparating) {
  Scene s = bare_scene(0.3, 0.0);
  const double v = 1.0;
  const double m = mass_of(s, kR);
  const PairLaw law = make_pair_law(s.tablet_material, s.tablet_material, 0.3, 0.0);
  const double dt = hertz_contact_time(0.5 * m, 0.5 * kR, law.e_star, v) / 50;
  Sim sim(s, tablets({{-kR, 0, 0}, {kR, 0, 0}}, {{0.5 * v, 0, 0}, {-0.5 * v, 0, 0}}, kR), dt);
  double v_rel_prev = -v;
  bool separating = false;
  for (int k = 0; k < 400; ++k) {
    sim.step();
    const double v_rel = sim.v(1).x - sim.v(0).x;  // > 0 separating
    if (v_rel > 0) separating = true;
    if (separating) {
      EXPECT_GE(v_rel, v_rel_prev - 1e-15) << "pulled back at step " << k;
    }
    v_rel_prev = v_rel;
  }
}

}  // namespace
}  // namespace drumsim::test
