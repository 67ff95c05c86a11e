// Analytic checks of the contact law (reference/contact-model.md, "Analytic checks").
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "dem_fixture.h"

namespace drumsim::test {
namespace {

constexpr double kR = 0.002;  // 4 mm tablets

// Head-on pair at relative speed v: e_measured = v_out / v_in. Steps per contact: `spc`.
double pair_restitution(double e, double v, double spc, double* contact_time = nullptr,
                        double* peak_overlap = nullptr) {
  Scene s = bare_scene(e, 0.3);
  const double m = mass_of(s, kR);
  const PairLaw law = make_pair_law(s.tablet_material, s.tablet_material, e, 0.3);
  const double tc = hertz_contact_time(0.5 * m, 0.5 * kR, law.e_star, v);
  const double dt = tc / spc;
  // Start just out of contact, approaching along x.
  const double gap = 0.5 * v * dt;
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

// Tablet onto a static plane at speed v (no gravity): e_measured = v_out / v_in.
double wall_restitution(double e, double v, double spc) {
  Scene s = bare_scene(e, 0.3);
  s.planes.push_back({{0, 0, 0}, {0, 1, 0}});
  const double m = mass_of(s, kR);
  const PairLaw law = make_pair_law(s.tablet_material, s.wall_material, e, 0.3);
  const double dt = hertz_contact_time(m, kR, law.e_star, v) / spc;
  Sim sim(s, tablets({{0, kR + v * dt, 0}}, {{0, -v, 0}}, kR), dt);
  for (int k = 0; k < 100000 && !(sim.x(0).y > kR && sim.v(0).y > 0); ++k) sim.step();
  return sim.v(0).y / v;
}

class Restitution : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

// e is independent of impact speed for alpha* with m* (Antypov & Elliott 2011).
// Tolerance: |e_measured - e| / e < 0.5 %, at 30 and 60 steps per contact.
TEST_P(Restitution, PairMatchesTargetWithinHalfPercent) {
  const auto [e, v, spc] = GetParam();
  EXPECT_NEAR(pair_restitution(e, v, spc), e, 0.005 * e) << "e=" << e << " v=" << v;
}

TEST_P(Restitution, WallMatchesTargetWithinHalfPercent) {
  const auto [e, v, spc] = GetParam();
  EXPECT_NEAR(wall_restitution(e, v, spc), e, 0.005 * e) << "e=" << e << " v=" << v;
}

INSTANTIATE_TEST_SUITE_P(AllCases, Restitution,
                         ::testing::Combine(::testing::Values(0.3, 0.5, 0.7, 0.9),
                                            ::testing::Values(0.01, 0.1, 1.0),
                                            ::testing::Values(30.0, 60.0)));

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
