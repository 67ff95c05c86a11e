// The material constants the contact law and the time step are built from, against the formula
// sheet's closed forms and the paper's own figures (the Hertz tests elsewhere use the code's E*,
// so a wrong E* or G* would shift simulation and theory together; 2026-12-16 physics review).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/model.h"
#include "core/scene.h"
#include "core/timestep.h"

namespace drumsim {
namespace {

// Two tablets of the paper's material (E = 1e5 Pa, nu = 0.3): E* = E / (2 (1 - nu^2)),
// G = E / (2 (1 + nu)), G* = G / (2 (2 - nu)); a tablet on a wall of another material:
// 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2, 1/G* = (2 - nu1)/G1 + (2 - nu2)/G2. To 1e-12.
TEST(MaterialLaws, EffectiveModuliFollowHertzAndMindlin) {
  MaterialDef t;  // the paper's defaults
  t.youngs_modulus = 1e5, t.poisson_ratio = 0.3;
  const PairLaw same = make_pair_law(t, t, 0.9, 0.3);
  EXPECT_NEAR(same.e_star, 1e5 / (2 * (1 - 0.09)), 1e-12 * 1e5);
  const double g = 1e5 / (2 * 1.3);
  EXPECT_NEAR(same.g_star, g / (2 * 1.7), 1e-12 * 1e5);
  MaterialDef w = t;
  w.youngs_modulus = 2e9, w.poisson_ratio = 0.25;
  const PairLaw mixed = make_pair_law(t, w, 0.9, 0.3);
  const double gw = 2e9 / (2 * 1.25);
  EXPECT_NEAR(mixed.e_star, 1 / ((1 - 0.09) / 1e5 + (1 - 0.0625) / 2e9), 1e-12 * 1e5);
  EXPECT_NEAR(mixed.g_star, 1 / (1.7 / g + 1.75 / gw), 1e-12 * 1e5);
}

// Rayleigh time dt_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766): the paper's 0.90 / 1.35 /
// 1.80 ms for d = 2 / 3 / 4 mm (rho 2690, E 1e5 Pa, nu 0.3), to the 0.5 % of their rounding.
TEST(MaterialLaws, RayleighTimeMatchesThePapersFigures) {
  MaterialDef m;
  m.density = 2690, m.youngs_modulus = 1e5, m.poisson_ratio = 0.3;
  const double expected[] = {0.90e-3, 1.35e-3, 1.80e-3};
  for (int k = 0; k < 3; ++k) {
    const double r = 0.5e-3 * (2 + k);
    EXPECT_NEAR(rayleigh_time(m, r), expected[k], 0.005 * expected[k]) << "d = " << 2 * r;
  }
}

// The Hertz contact time at the paper's 0.3 m/s lies in the formula sheet's 1.7-3.4 ms for
// d = 2-4 mm (tablet-tablet, m* = m/2, R* = R/2), and t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
TEST(MaterialLaws, HertzContactTimeAtThePapersSpeed) {
  MaterialDef m;
  m.density = 2690, m.youngs_modulus = 1e5, m.poisson_ratio = 0.3;
  const PairLaw law = make_pair_law(m, m, 0.9, 0.3);
  for (double d : {0.002, 0.004}) {
    const double r = d / 2, mass = 2690 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double tc = hertz_contact_time(mass / 2, r / 2, law.e_star, 0.3);
    EXPECT_NEAR(tc,
                2.868 * std::pow(mass * mass / 4 / (r / 2 * law.e_star * law.e_star * 0.3), 0.2),
                1e-12);
    EXPECT_GT(tc, 1.7e-3 * 0.95) << d;
    EXPECT_LT(tc, 3.4e-3 * 1.05) << d;
  }
}

// The reference impact speed counts the drum wall's speed Omega R_d whichever way it turns: at
// -1000 rpm it is 3.14 m/s, as at +1000 (it fell back to free fall, 1.08 m/s, and the automatic
// step was 24 % longer for the reversed drum; 2026-12-17 walkthrough).
TEST(TimeStep, AReversedDrumNeedsTheSameStep) {
  Scene forward, reverse;
  forward.drum.rpm = 1000;
  reverse.drum.rpm = -1000;
  const double wall = 1000 * 2 * std::numbers::pi / 60 * 0.5 * forward.drum.diameter;
  EXPECT_NEAR(reference_impact_speed(forward, 0), wall, 1e-12);
  EXPECT_EQ(reference_impact_speed(reverse, 0), reference_impact_speed(forward, 0));
  const std::vector<double> radius(10, 0.002);
  EXPECT_EQ(resolve_time_step(reverse, radius, 0).dt, resolve_time_step(forward, radius, 0).dt);
}

// The dashpot bounds the step at low restitution: alpha* grows as e falls, and at e = 1e-4 the
// contact-time step damped more than twice a contact's speed per step (unstable: the run failed
// while settling). The automatic step keeps dt x rate <= 0.5, the rate the faster of the normal
// dashpot's eta_n / m* = alpha* sqrt(k_n / m*) delta_max^(1/4) and the tangential one's
// eta_t / (2 m* / 7), at v_ref's elastic peak overlap (written out here for a pair, whose rates
// are 2^(1/5) the wall's with one material); at e = 0.9 it is far from binding (the default
// step is unchanged). A user step past dt x rate = 1 is refused, naming why.
TEST(TimeStep, TheDashpotBoundsTheStepAtLowRestitution) {
  Scene s;
  const std::vector<double> radius(10, 0.002);
  const TimeStepInfo high = resolve_time_step(s, radius, 0);
  EXPECT_EQ(high.dt, std::min(kAutoRayleighFraction * high.rayleigh,
                              high.contact_time / kAutoStepsPerContact));
  EXPECT_LT(high.dt * high.damping_rate, 0.05);
  s.tablet_material.restitution = s.wall_material.restitution = 1e-4;
  const TimeStepInfo low = resolve_time_step(s, radius, 0);
  const double m = 0.5 * s.tablet_material.density * 4.0 / 3.0 * std::numbers::pi * 8e-9;
  const double r = 0.001, v = low.v_ref;  // m* = m/2, R* = r/2: a pair of tablets
  const PairLaw tt = make_pair_law(s.tablet_material, s.tablet_material, 1e-4, 0);
  const double kn = 4.0 / 3.0 * tt.e_star * std::sqrt(r);
  const double peak = std::pow(15 * m * v * v / (16 * std::sqrt(r) * tt.e_star), 0.4);
  const double normal = tt.alpha_star * std::sqrt(kn / m) * std::pow(peak, 0.25);
  // The tangential dashpot on the contact point's mass 2 m* / 7 is the faster one:
  // eta_t = 2 sqrt(5/6) (alpha* / sqrt 5) sqrt(m* k_t), k_t = 8 G* sqrt(R* delta).
  const double kt = 8 * tt.g_star * std::sqrt(r * peak);
  const double rate = 2 * std::sqrt(5.0 / 6.0) * tt.alpha_star / std::sqrt(5.0) *
                      std::sqrt(m * kt) / (2 * m / 7);
  // = 3.5 x 2 sqrt(1/6) x sqrt(6 G* / E*), 3.18 at nu = 0.3
  EXPECT_NEAR(rate / normal, 3.5 * 2 * std::sqrt(1.0 / 6) * std::sqrt(6 * tt.g_star / tt.e_star),
              1e-9);
  EXPECT_NEAR(low.damping_rate, rate, 1e-9 * rate);
  EXPECT_NEAR(low.dt, kAutoDampingPerStep / rate, 1e-12 * low.dt);
  s.simulation.dt = low.contact_time / 30;
  try {
    resolve_time_step(s, radius, 0);
    ADD_FAILURE() << "dt = t_c / 30 accepted at e = 1e-4";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too long for the dashpots of this restitution"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace drumsim
