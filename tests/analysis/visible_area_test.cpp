// Exact visible area (visible_area.h) against analytic circle geometry and brute-force sampling.
#include "analysis/visible_area.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace drumsim {
namespace {

constexpr double kPi = std::numbers::pi;
// The method is exact: agreement with closed forms is required to rounding level.
constexpr double kExactTol = 1e-12;

double disk_area(double r) { return kPi * r * r; }

// Reference by midpoint sampling of the tablet's disk on an n x n grid: fraction of points
// inside the zone and outside every occluder. Its error is O(perimeter x h / area), about
// 2e-4 for n = 2000 on these shapes.
double sampled_fraction(const Disk& t, const Disk& z, const std::vector<Disk>& occ, int n) {
  long in = 0, total = 0;
  const double h = 2 * t.r / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = t.x - t.r + (i + 0.5) * h, y = t.y - t.r + (j + 0.5) * h;
      if ((x - t.x) * (x - t.x) + (y - t.y) * (y - t.y) >= t.r * t.r) continue;
      ++total;
      if ((x - z.x) * (x - z.x) + (y - z.y) * (y - z.y) >= z.r * z.r) continue;
      bool hidden = false;
      for (const Disk& o : occ) hidden |= (x - o.x) * (x - o.x) + (y - o.y) * (y - o.y) < o.r * o.r;
      in += !hidden;
    }
  return static_cast<double>(in) / total;
}

TEST(VisibleArea, LoneTabletInsideZoneIsWhole) {
  const Disk t{0.001, -0.002, 0.002}, z{0, 0, 0.008};
  EXPECT_DOUBLE_EQ(visible_area(t, z, {}) / disk_area(t.r), 1.0);
}

TEST(VisibleArea, TabletOutsideZoneIsZero) {
  EXPECT_EQ(visible_area({0.011, 0, 0.002}, {0, 0, 0.008}, {}), 0.0);
  EXPECT_EQ(visible_area({0.010, 0, 0.002}, {0, 0, 0.008}, {}), 0.0);  // touching from outside
}

TEST(VisibleArea, StraddlingTheZoneEdgeMatchesLens) {
  // Centre on the circle: the part inside is the lens of radii r, R at distance R (about half).
  const double r = 0.002, R = 0.008;
  for (double d : {R - 0.0015, R, R + 0.001}) {
    const double a = visible_area({d, 0, r}, {0, 0, R}, {});
    EXPECT_NEAR(a / disk_area(r), lens_area(r, R, d) / disk_area(r), kExactTol) << d;
  }
  EXPECT_NEAR(lens_area(r, R, R) / disk_area(r), 0.5, 0.05);
}

TEST(VisibleArea, FullyHiddenIsZero) {
  const Disk t{0.002, 0.001, 0.002}, z{0, 0, 0.008};
  const std::vector<Disk> same{t};
  EXPECT_EQ(visible_area(t, z, same), 0.0);  // directly behind an equal tablet
  const std::vector<Disk> bigger{{0.0021, 0.001, 0.0025}};
  EXPECT_EQ(visible_area(t, z, bigger), 0.0);
  // Covered by the union of two, neither covering alone (their crossings lie outside the disk).
  const std::vector<Disk> two{{0.001, 0.001, 0.0023}, {0.003, 0.001, 0.0023}};
  EXPECT_NEAR(visible_area(t, z, two) / disk_area(t.r), 0.0, kExactTol);
}

TEST(VisibleArea, PartialOcclusionByOneNeighbourMatchesLens) {
  // alpha = 1 - lens(r, r, d) / (pi r^2) for an occluder at distance d, all inside the zone.
  const double r = 0.002;
  for (double d : {0.0001, 0.001, 0.002, 0.0035, 0.00399}) {
    const Disk t{0.001, 0.0005, r};
    const std::vector<Disk> occ{{t.x + d * 0.6, t.y + d * 0.8, r}};
    const double a = visible_area(t, {0, 0, 0.008}, occ) / disk_area(r);
    EXPECT_NEAR(a, 1 - lens_area(r, r, d) / disk_area(r), kExactTol) << d;
  }
  // A smaller tablet in front, wholly inside the disk: alpha = 1 - (r_s / r)^2.
  const std::vector<Disk> small{{0.0005, 0.0, 0.001}};
  EXPECT_NEAR(visible_area({0, 0, r}, {0, 0, 0.008}, small) / disk_area(r), 0.75, kExactTol);
}

TEST(VisibleArea, TangentAndSymmetricConfigurations) {
  // Occluder internally tangent to the tablet at the point where a symmetric zone arc has its
  // midpoint: the sweep must not depend on where arcs are sampled.
  const double r = 0.001;
  const Disk t{0, 0, r};
  const std::vector<Disk> occ{{0.5 * r, 0, 0.5 * r}};
  const Disk z{1.5 * r, 0, r};  // crosses the tablet symmetrically about the x axis
  const double expect = lens_area(r, r, 1.5 * r) - lens_area(0.5 * r, r, r);  // occ lens with z
  EXPECT_NEAR(visible_area(t, z, occ) / disk_area(r), expect / disk_area(r), kExactTol);
}

TEST(VisibleArea, RandomArrangementsAgreeWithSampling) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const Disk t{0.004 * u(rng), 0.004 * u(rng), 0.002};
    const Disk z{0, 0, 0.005};
    std::vector<Disk> occ;
    for (int k = 0; k < 1 + trial % 6; ++k)
      occ.push_back({t.x + 0.003 * u(rng), t.y + 0.003 * u(rng), 0.0015 + 0.0007 * u(rng)});
    const double exact = visible_area(t, z, occ) / disk_area(t.r);
    EXPECT_NEAR(exact, sampled_fraction(t, z, occ, 1000), 2e-3) << trial;
  }
}

}  // namespace
}  // namespace drumsim
