// Surface ratio of 3-D arrangements (surface_ratio.h): hand-built cases with analytic answers,
// and the culled, gridded computation against an O(N^2) reference on a random packing.
#include "analysis/surface_ratio.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace drumsim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kExactTol = 1e-12;  // exact geometry: rounding only

// Tablets as a frame (positions n x 3, radii n).
struct Tablets {
  std::vector<int> id;
  std::vector<double> pos, radius;
  void add(const Vec3& p, double r) {
    id.push_back(static_cast<int>(id.size()));
    pos.insert(pos.end(), {p.x, p.y, p.z});
    radius.push_back(r);
  }
  FrameView view() const {
    FrameView f;
    f.n = static_cast<int>(id.size());
    f.id = id.data(), f.pos = pos.data(), f.radius = radius.data();
    return f;
  }
};

SprayZone zone_at(const Vec3& c, const Vec3& d, double radius) {
  return {true, c, normalized(d), radius};
}

std::vector<double> alphas(const Tablets& t, const SprayZone& z) {
  SurfaceRatio sr;
  std::vector<double> a;
  sr.compute(t.view(), z, a);
  return a;
}

// Directions to run each case along: the bed's -y, and an oblique one.
const Vec3 kDirections[] = {{0, -1, 0}, {0.3, -1, 0.2}};

TEST(SurfaceRatio, LoneTabletInZoneIsOne) {
  for (const Vec3& d : kDirections) {
    Tablets t;
    t.add({0.001, -0.01, 0.002}, 0.002);
    const SprayZone z = zone_at({0, 0, 0}, d, 0.008);
    // Place it on the beam axis, 1 cm along d from the centre.
    t.pos = {z.direction.x * 0.01, z.direction.y * 0.01, z.direction.z * 0.01};
    EXPECT_EQ(alphas(t, z)[0], 1.0);
  }
}

TEST(SurfaceRatio, TabletBehindAnotherIsHidden) {
  for (const Vec3& d : kDirections) {
    const SprayZone z = zone_at({0, 0, 0}, d, 0.008);
    Tablets t;
    t.add(z.direction * 0.015, 0.002);  // far
    t.add(z.direction * 0.005, 0.002);  // near, on the same line
    const auto a = alphas(t, z);
    EXPECT_EQ(a[0], 0.0);
    EXPECT_EQ(a[1], 1.0);
  }
}

TEST(SurfaceRatio, HalfOutsideTheZoneMatchesLens) {
  const double r = 0.002, R = 0.008;
  for (const Vec3& d : kDirections) {
    const SprayZone z = zone_at({0.001, -0.002, 0.0005}, d, R);
    Vec3 e1, e2;
    perpendicular_basis(z.direction, e1, e2);
    Tablets t;
    t.add(z.center + e1 * (R * 0.6) + e2 * (R * 0.8) + z.direction * 0.004, r);  // centre on edge
    EXPECT_NEAR(alphas(t, z)[0], lens_area(r, R, R) / (kPi * r * r), kExactTol);
  }
}

TEST(SurfaceRatio, PartialOcclusionMatchesLens) {
  const double r = 0.002;
  for (const Vec3& d : kDirections) {
    const SprayZone z = zone_at({0, 0, 0}, d, 0.008);
    Vec3 e1, e2;
    perpendicular_basis(z.direction, e1, e2);
    for (double sep : {0.0005, 0.002, 0.0039}) {
      Tablets t;
      t.add(z.direction * 0.010, r);                // behind
      t.add(z.direction * 0.006 + e1 * sep, r);     // in front, shifted sideways by sep
      t.add(z.direction * 0.020 + e2 * 0.0045, r);  // behind both, not overlapping the first
      const auto a = alphas(t, z);
      EXPECT_NEAR(a[0], 1 - lens_area(r, r, sep) / (kPi * r * r), kExactTol) << sep;
      EXPECT_EQ(a[1], 1.0);
    }
  }
}

TEST(SurfaceRatio, OrderOfTabletsDoesNotMatter) {
  const SprayZone z = zone_at({0, 0, 0}, {0, -1, 0}, 0.008);
  Tablets t;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 60; ++i) t.add({0.01 * u(rng), -0.01 + 0.008 * u(rng), 0.01 * u(rng)}, 0.002);
  const auto a = alphas(t, z);
  Tablets rev;
  for (int i = 59; i >= 0; --i) rev.add({t.pos[3 * i], t.pos[3 * i + 1], t.pos[3 * i + 2]}, 0.002);
  const auto b = alphas(rev, z);
  for (int i = 0; i < 60; ++i) EXPECT_NEAR(a[i], b[59 - i], kExactTol);
}

// Reference without culling or grid: every nearer tablet is an occluder.
std::vector<double> brute_force(const Tablets& t, const SprayZone& z) {
  Vec3 e1, e2;
  perpendicular_basis(z.direction, e1, e2);
  const int n = static_cast<int>(t.radius.size());
  std::vector<double> a(n, 0.0);
  for (int i = 0; i < n; ++i) {
    const Vec3 pi = Vec3::load(&t.pos[3 * i]) - z.center;
    std::vector<Disk> occ;
    for (int j = 0; j < n; ++j) {
      const Vec3 pj = Vec3::load(&t.pos[3 * j]) - z.center;
      const double di = dot(pi, z.direction), dj = dot(pj, z.direction);
      if (dj < di || (dj == di && j < i)) occ.push_back({dot(pj, e1), dot(pj, e2), t.radius[j]});
    }
    a[i] = visible_area({dot(pi, e1), dot(pi, e2), t.radius[i]}, {0, 0, z.radius}, occ) /
           (kPi * t.radius[i] * t.radius[i]);
  }
  return a;
}

TEST(SurfaceRatio, CulledGridEqualsBruteForceOnRandomPacking) {
  // Non-overlapping spheres of two sizes in a box under the zone (random sequential addition).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  Tablets t;
  for (int tries = 0; tries < 20000 && t.radius.size() < 400; ++tries) {
    const double r = u(rng) < 0.5 ? 0.0015 : 0.002;
    const Vec3 p{-0.012 + 0.024 * u(rng), -0.02 + 0.012 * u(rng), -0.012 + 0.024 * u(rng)};
    bool free = true;
    for (std::size_t j = 0; j < t.radius.size() && free; ++j)
      free = norm(p - Vec3::load(&t.pos[3 * j])) >= r + t.radius[j];
    if (free) t.add(p, r);
  }
  for (const Vec3& d : kDirections) {
    const SprayZone z = zone_at({0, 0, 0}, d, 0.008);
    SurfaceRatio sr;
    std::vector<double> a;
    sr.compute(t.view(), z, a);
    const auto ref = brute_force(t, z);
    int visible = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_NEAR(a[i], ref[i], kExactTol) << i;
      visible += a[i] > 0;
    }
    EXPECT_EQ(visible, sr.visible());
    EXPECT_GT(visible, 10);
    EXPECT_LT(visible, sr.candidates());
  }
}

}  // namespace
}  // namespace drumsim
