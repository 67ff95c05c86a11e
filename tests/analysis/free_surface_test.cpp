// Free-surface fit and steady state (free_surface.h) on synthetic beds and angle series.
#include "analysis/free_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace drumsim {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

struct Bed {
  std::vector<int> id;
  std::vector<double> pos, radius;
  FrameView view() const {
    FrameView f;
    f.n = static_cast<int>(id.size());
    f.id = id.data(), f.pos = pos.data(), f.radius = radius.data();
    return f;
  }
  void add(double x, double y, double z, double r) {
    id.push_back(static_cast<int>(id.size()));
    pos.insert(pos.end(), {x, y, z});
    radius.push_back(r);
  }
};

// A rough inclined bed of 4 mm spheres in the 60 mm drum: vertical stacks on a 4 mm (x, z)
// grid, each stack's top tablet a random 0..1 diameter below the plane whose upward normal is
// (-sin a, cos a) at signed distance rho from the axis (the tops then lie 0..d under it).
// `mirror` flips x.
Bed inclined_bed(double angle_deg, double rho, bool mirror, unsigned seed) {
  const double r = 0.002, rd = 0.03, a = angle_deg * kDeg;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Bed b;
  for (double x = -0.028; x <= 0.028; x += 2 * r)
    for (double z = -0.028; z <= 0.028; z += 2 * r) {
      const double top = (rho + std::sin(a) * x) / std::cos(a) - r - 2 * r * u(rng);
      for (double y = top; y > -rd; y -= 2 * r)
        if (std::hypot(x, y) <= rd - r) b.add(mirror ? -x : x, y, z, r);
    }
  return b;
}

DrumGeometry drum(double rpm) {
  Scene s;
  s.drum.rpm = rpm;
  return drum_geometry(s);
}

TEST(FreeSurface, InclinedBedGivesItsAngleAndMidChord) {
  // Roughness of one diameter gives each fit ~1 deg of noise (9 columns); the mean over seeds
  // shows there is no bias.
  for (double angle : {0.0, 25.0, 35.0}) {
    const double rho = -0.004;
    double sum = 0;
    const int seeds = 10;
    for (int seed = 1; seed <= seeds; ++seed) {
      const Bed b = inclined_bed(angle, rho, false, seed);
      FreeSurfaceFitter fitter(drum(50));
      const SurfaceFit f = fitter.fit(b.view());
      ASSERT_TRUE(f.ok);
      sum += f.angle_deg;
      EXPECT_NEAR(f.angle_deg, angle, 2.5);
      EXPECT_NEAR(f.angle_pca_deg, angle, 4.0);    // diagnostic: the segment's principal axis
      EXPECT_NEAR(f.angle_chord_deg, angle, 6.0);  // diagnostic: wall columns included
      EXPECT_GE(f.columns, 6);
      // Mid-chord: the foot of the perpendicular from the axis; the tops lie 0..d below the
      // plane, so the fitted line sits about a radius under it.
      const Vec3 c = surface_center(drum(50), f.slope, f.offset, f.h_mid);
      const double a = angle * kDeg;
      EXPECT_NEAR(c.x, -std::sin(a) * (rho - 0.002), 0.0015);
      EXPECT_NEAR(c.y, std::cos(a) * (rho - 0.002), 0.0015);
      EXPECT_EQ(c.z, 0.0);
      const Vec3 n = surface_inward_normal(drum(50), f.slope);
      EXPECT_NEAR(n.x, std::sin(f.slope), 1e-15);
      EXPECT_NEAR(n.y, -std::cos(f.slope), 1e-15);
    }
    EXPECT_NEAR(sum / seeds, angle, 0.5);
  }
}

TEST(FreeSurface, AngleSignFollowsTheRotation) {
  // The mirror image in a drum turning the other way gives the same (positive) angle.
  FreeSurfaceFitter ccw(drum(50)), cw(drum(-50));
  const double a = ccw.fit(inclined_bed(30, -0.004, false, 2).view()).angle_deg;
  EXPECT_GT(a, 25);
  EXPECT_NEAR(cw.fit(inclined_bed(30, -0.004, true, 2).view()).angle_deg, a, 1e-9);
}

TEST(FreeSurface, SaltatingTabletsDoNotTiltIt) {
  Bed b = inclined_bed(30, -0.004, false, 3);
  FreeSurfaceFitter fitter(drum(50));
  const double clean = fitter.fit(b.view()).angle_deg;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 12; ++k) {  // fliers 5-10 mm above the surface
    const double x = 0.015 * u(rng), lift = 0.0075 + 0.0025 * u(rng);
    b.add(x, std::tan(30 * kDeg) * x - 0.004 / std::cos(30 * kDeg) + lift, 0.02 * u(rng), 0.002);
  }
  EXPECT_NEAR(fitter.fit(b.view()).angle_deg, clean, 0.5);
}

TEST(SteadyState, ExponentialRiseThenSteady) {
  std::vector<double> t, a;
  for (int k = 0; k <= 5000; ++k) {
    const double tk = k * 0.002;
    t.push_back(tk);
    a.push_back(30 * (1 - std::exp(-tk / 0.3)) + 0.5 * std::sin(2 * std::numbers::pi * tk / 0.4));
  }
  const SteadyState s = detect_steady_state(t, a, 1.0, 0.5);
  ASSERT_TRUE(s.steady);
  // 30 exp(-t / 0.3) < 1 from t = 0.3 ln 30 = 1.02 s (the centred average lags slightly).
  EXPECT_NEAR(s.after_s, 1.02, 0.15);
  EXPECT_NEAR(s.angle_deg, 30, 0.1);
  EXPECT_NEAR(s.angle_std_deg, 0.5 / std::sqrt(2), 0.05);  // the sine's rms
}

// A last short avalanche (4 deg below for the last 0.3 s of 10 s): the centred average whose
// window the series' end cuts off (0.6 s of the 1.2) fell 2 deg below, outside the 1 deg band
// of the final mean (30 - 4 x 0.3 / 2.5 = 29.52), and the run was not steady; the whole windows
// stay within 30 - 4 x 0.3 / 1.2 = 29.0, 0.52 from it.
TEST(SteadyState, AWindowCutByTheEndIsNotTested) {
  std::vector<double> t, a;
  for (int k = 0; k <= 5000; ++k) {
    const double tk = k * 0.002;
    t.push_back(tk);
    a.push_back(tk > 10 - 0.3 ? 26.0 : 30.0);
  }
  const SteadyState s = detect_steady_state(t, a, 1.0, 1.2);
  EXPECT_TRUE(s.steady);
  EXPECT_NEAR(s.after_s, 0.6, 0.01);  // the first whole window's centre
  EXPECT_NEAR(s.final_mean_deg, 30 - 4 * 0.3 / 2.5, 0.01);
}

// A run shorter than twice the window cannot tell: a constant angle over 1.5 s with the default
// scene's 2.4 s window was "steady from 0".
TEST(SteadyState, ASeriesShorterThanTwiceTheWindowIsNotSteady) {
  std::vector<double> t, a;
  for (int k = 0; k <= 750; ++k) t.push_back(k * 0.002), a.push_back(22.0);
  EXPECT_FALSE(detect_steady_state(t, a, 1.0, 2.4).steady);
  EXPECT_FALSE(detect_steady_state(t, a, 1.0, 1.0).steady);  // tests [0.5, 1.0] only
  const SteadyState s = detect_steady_state(t, a, 1.0, 0.7);  // reaches t_q = 1.125
  EXPECT_TRUE(s.steady);
  EXPECT_NEAR(s.angle_deg, 22.0, 1e-12);
}

TEST(SteadyState, DriftIsNotSteady) {
  std::vector<double> t, a;
  for (int k = 0; k <= 1000; ++k) t.push_back(k * 0.01), a.push_back(3 * k * 0.01);
  const SteadyState s = detect_steady_state(t, a, 1.0, 0.5);
  EXPECT_FALSE(s.steady);
  EXPECT_TRUE(std::isnan(s.after_s));
}

}  // namespace
}  // namespace drumsim
