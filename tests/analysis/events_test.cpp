// Event counting, surface and circulation times, CoV and the power-law fit (events.h) on
// synthetic alpha signals with hand-computed answers.
#include "analysis/events.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

namespace drumsim {
namespace {

constexpr double kTol = 1e-12;

// Feeds `samples` samples at t_k = k dt of alpha_i(k) for n tablets.
EventCounter run(int n, int samples, double dt, const std::function<double(int, int)>& alpha,
                 double debounce = 0) {
  EventCounter c;
  c.reset(n, 0.5, debounce);
  std::vector<double> a(n);
  for (int k = 0; k < samples; ++k) {
    for (int i = 0; i < n; ++i) a[i] = alpha(i, k);
    c.add_sample(k * dt, a.data());
  }
  return c;
}

TEST(Events, SquareWave) {
  // Above threshold for 3 of every 10 samples, dt = 0.01 s, 100 samples: 10 events of 0.03 s,
  // starts 0.1 s apart.
  const EventCounter c = run(1, 100, 0.01, [](int, int k) { return k % 10 < 3 ? 1.0 : 0.0; });
  EXPECT_EQ(c.events()[0], 10);
  EXPECT_NEAR(c.surface_time()[0], 0.30, kTol);
  EXPECT_NEAR(c.mean_circulation(0, false), 0.10, kTol);
  EXPECT_NEAR(c.window(), 0.99, kTol);
  EXPECT_NEAR(c.first_event(0), 0.0, kTol);
}

TEST(Events, ThresholdIsStrictAndWindowEndCounts) {
  // alpha == threshold is not an event; an event still running at the end lasts to the last
  // sample.
  const EventCounter c = run(2, 10, 0.1, [](int i, int k) {
    if (i == 0) return 0.5;
    return k >= 7 ? 0.9 : 0.2;
  });
  EXPECT_EQ(c.events()[0], 0);
  EXPECT_EQ(c.surface_time()[0], 0.0);
  EXPECT_EQ(c.events()[1], 1);
  EXPECT_NEAR(c.surface_time()[1], 0.2, kTol);  // samples 7, 8 credit 0.1 each; 9 is the end
  EXPECT_TRUE(std::isnan(c.mean_circulation(1, false)));
}

TEST(Events, UnevenSamplingUsesActualIntervals) {
  EventCounter c;
  c.reset(1, 0.5, 0);
  const double t[] = {0, 0.01, 0.03, 0.06, 0.10};
  const double a[] = {0, 1, 1, 0, 0};
  for (int k = 0; k < 5; ++k) c.add_sample(t[k], &a[k]);
  EXPECT_NEAR(c.surface_time()[0], 0.05, kTol);  // [0.01, 0.06)
}

TEST(Events, DebounceMergesShortGaps) {
  // One pass: above 5, below 1 (flicker), above 5; passes every 40 samples; dt = 0.01.
  auto flicker = [](int, int k) {
    const int p = k % 40;
    return (p < 5 || (p >= 6 && p < 11)) ? 0.8 : 0.1;
  };
  const EventCounter lit = run(1, 200, 0.01, flicker, 0.0);
  const EventCounter deb = run(1, 200, 0.01, flicker, 0.015);
  EXPECT_EQ(lit.events()[0], 10);
  EXPECT_EQ(lit.events_debounced()[0], 10);  // debounce 0 = literal
  EXPECT_EQ(deb.events()[0], 10);            // literal count unchanged
  EXPECT_EQ(deb.events_debounced()[0], 5);
  EXPECT_NEAR(deb.surface_time()[0], lit.surface_time()[0], kTol);  // time above threshold
  // Literal starts at 0, .06, .40, .46, ...: mean interval (1.66 - 0) / 9; debounced 0.40.
  EXPECT_NEAR(lit.mean_circulation(0, false), 1.66 / 9, kTol);
  EXPECT_NEAR(deb.mean_circulation(0, true), 0.40, kTol);
}

TEST(Events, PopulationStatisticsOverTablets) {
  // Tablet i is above threshold for i samples of 0.1 s at the start (T = 0, .1, .2, .3), and
  // tablet 3 also re-enters at sample 8: two events, interval 0.8 s.
  const EventCounter c = run(4, 10, 0.1, [](int i, int k) {
    if (i == 3 && k == 8) return 1.0;
    return k < i ? 1.0 : 0.0;
  });
  const CoatingStats s = coating_stats(c);
  // T = {0, .1, .2, .4}: mean .175, population sigma sqrt(mean of squared deviations).
  EXPECT_NEAR(s.surface_time_mean_s, 0.175, kTol);
  const double var = (0.175 * 0.175 + 0.075 * 0.075 + 0.025 * 0.025 + 0.225 * 0.225) / 4;
  EXPECT_NEAR(s.surface_time_std_s, std::sqrt(var), kTol);
  EXPECT_NEAR(s.cov, std::sqrt(var) / 0.175, kTol);
  EXPECT_EQ(s.tablets_with_2plus_events, 1);
  EXPECT_EQ(s.tablets_with_fewer_events, 3);
  EXPECT_NEAR(s.circulation_time_mean_s, 0.8, kTol);
  EXPECT_NEAR(s.fraction_never_sprayed, 0.25, kTol);
  EXPECT_NEAR(s.events_mean, 1.0, kTol);  // 0 + 1 + 1 + 2 events over 4 tablets
}

TEST(PowerLaw, RecoversExponentAndTargetTimes) {
  std::vector<double> x, y;
  for (int k = 1; k <= 5000; ++k)
    x.push_back(k * 0.002), y.push_back(2 * std::pow(k * 0.002, -0.5));
  const PowerLawFit f = fit_power_law(x, y, 2.0, 10.0);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.exponent, -0.5, 1e-12);
  EXPECT_NEAR(f.prefactor, 2.0, 1e-11);
  EXPECT_NEAR(f.x_at(0.10), 400.0, 1e-8);  // (0.1 / 2)^(-2)
  EXPECT_NEAR(f.x_at(0.05), 1600.0, 1e-7);
  // Not beyond 1000 times the fitted range (here 10): 0.025 -> 6400, 0.01 -> 40000.
  EXPECT_NEAR(f.x_at(0.025), 6400.0, 1e-6);
  EXPECT_TRUE(std::isnan(f.x_at(0.01)));
  EXPECT_NEAR(f.x_at_unlimited(0.01), 40000.0, 1e-5);  // what the fit says, reported apart
  EXPECT_EQ(f.why_no_x_at(0.025), "");
  EXPECT_NE(f.why_no_x_at(0.01).find("only at 4e+04 s, 4000 times"), std::string::npos)
      << f.why_no_x_at(0.01);
  EXPECT_GE(f.points, 40);
  // A rising curve has no time to reach a lower target.
  for (double& v : y) v = 1 / v;
  const PowerLawFit rising = fit_power_law(x, y, 2.0, 10.0);
  EXPECT_TRUE(std::isnan(rising.x_at(0.1)));
  EXPECT_TRUE(std::isnan(rising.x_at_unlimited(0.1)));
  EXPECT_NE(rising.why_no_x_at(0.1).find("does not fall (exponent 0.5)"), std::string::npos)
      << rising.why_no_x_at(0.1);
  // Nor does a fit that does not describe the data: a faint fall under noise (r^2 well below
  // 0.9) extrapolated to 1e44 s.
  for (int k = 0; k < 5000; ++k) y[k] = 1.5 - 1e-4 * x[k] + (k % 2 ? 0.05 : -0.05);
  const PowerLawFit noisy = fit_power_law(x, y, 2.0, 10.0);
  ASSERT_TRUE(noisy.ok);
  EXPECT_LT(noisy.exponent, 0.0);
  EXPECT_LT(noisy.r2, PowerLawFit::kMinR2);
  EXPECT_TRUE(std::isnan(noisy.x_at(0.1)));
  EXPECT_TRUE(std::isnan(noisy.x_at_unlimited(0.1)));
  EXPECT_NE(noisy.why_no_x_at(0.1).find("describes the data poorly (r^2 = "), std::string::npos)
      << noisy.why_no_x_at(0.1);
  EXPECT_NE(PowerLawFit{}.why_no_x_at(0.1).find("no fit"), std::string::npos);
}

}  // namespace
}  // namespace drumsim
