// A short drum run of the default scene: the bed lifts on the rising side and forms an inclined
// free surface (the dynamic angle of repose of this material is ~25-30 deg).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "backends/backend.h"
#include "core/error.h"
#include "io/scene_io.h"
#include "sim/fill.h"
#include "sim/prepare.h"

namespace drumsim {
namespace {

TEST(Drum, BedLiftsAndFormsAnInclinedSurface) {
  Scene scene = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                           {"simulation.settle=0.3"});
  Prepared p = prepare(scene);
  ASSERT_GT(p.model.n, 800);
  auto dem = make_backend("dem", {});
  dem->init(p.model, p.state);
  dem->step(p.model, p.state, static_cast<int>(std::lround(1.5 / p.model.dt)));

  // Centroid of the bed: turned towards +x (the drum turns counter-clockwise about +z, so its
  // bottom moves towards +x and carries the bed up that side).
  double cx = 0, cy = 0;
  for (int i = 0; i < p.state.n; ++i) {
    cx += p.state.pos[3 * i];
    cy += p.state.pos[3 * i + 1];
  }
  cx /= p.state.n;
  cy /= p.state.n;
  const double centroid_angle = std::atan2(cx, -cy) * 180 / std::numbers::pi;
  EXPECT_GT(centroid_angle, 12.0);
  EXPECT_LT(centroid_angle, 45.0);

  // Free surface: the highest tablet top per 4 mm column across the middle 60 % of the chord,
  // fitted with a line; it rises towards +x at 15-45 deg.
  const double rd = p.model.drum_radius;
  std::vector<double> top(9, -1e9);
  for (int i = 0; i < p.state.n; ++i) {
    const int c = static_cast<int>((p.state.pos[3 * i] + 0.6 * rd) / (1.2 * rd / 9));
    if (c >= 0 && c < 9) top[c] = std::max(top[c], p.state.pos[3 * i + 1]);
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int c = 0; c < 9; ++c) {
    const double x = -0.6 * rd + (c + 0.5) * 1.2 * rd / 9;
    sx += x; sy += top[c]; sxx += x * x; sxy += x * top[c];
  }
  const double slope = (9 * sxy - sx * sy) / (9 * sxx - sx * sx);
  const double surface_angle = std::atan(slope) * 180 / std::numbers::pi;
  EXPECT_GT(surface_angle, 15.0);
  EXPECT_LT(surface_angle, 45.0);
  // Nothing escaped (the guard would have thrown) and overlaps stayed moderate.
  EXPECT_LT(dem->max_overlap_ratio(), 0.5);
  RecordProperty("centroid_angle_deg", std::to_string(centroid_angle));
  RecordProperty("surface_angle_deg", std::to_string(surface_angle));
  std::printf("centroid angle %.1f deg, surface angle %.1f deg\n", centroid_angle, surface_angle);
}

}  // namespace
}  // namespace drumsim

namespace drumsim {
namespace {

// The random fill's lattice is 2.2 r_max apart; a fill that does not fit there takes a tighter
// one (2.1, 2.05, 2.03 r_max) with a smaller jitter. Fill 0.6 of the default drum (1,822 tablets,
// the schema's upper end) used to be refused ("do not fit", above ~0.47); now every pair of the
// fill is at least 2.02 r_max apart (centre to centre: a gap of 0.02 r_max) and every tablet is
// inside the drum. Fill 0.3 keeps the 2.2 lattice: its nearest pair is farther apart.
TEST(Fill, DenseFillsTakeATighterLatticeAndKeepTheirGap) {
  double nearest[2] = {};
  for (int k = 0; k < 2; ++k) {
    const Scene scene = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                                   {k ? "tablets.fill=0.6" : "tablets.fill=0.3"});
    const std::int64_t count = tablets_for_fill(scene);
    const TabletSet t = make_random_fill(scene, static_cast<int>(count), 1);
    ASSERT_EQ(static_cast<std::int64_t>(t.radius.size()), count);
    const double r = 0.5 * scene.tablets.diameter;
    double d2 = 1e300;
    for (std::size_t i = 0; i < t.radius.size(); ++i) {
      const Vec3 xi{t.pos[3 * i], t.pos[3 * i + 1], t.pos[3 * i + 2]};
      EXPECT_LE(std::hypot(xi.x, xi.y) + r, 0.5 * scene.drum.diameter);
      EXPECT_LE(std::abs(xi.z) + r, 0.5 * scene.drum.length);
      for (std::size_t j = i + 1; j < t.radius.size(); ++j) {
        const Vec3 d = Vec3{t.pos[3 * j], t.pos[3 * j + 1], t.pos[3 * j + 2]} - xi;
        d2 = std::min(d2, dot(d, d));
      }
    }
    nearest[k] = std::sqrt(d2) / r;
    EXPECT_GE(nearest[k], 2.02 * (1 - 1e-12)) << (k ? "fill 0.6" : "fill 0.3");
  }
  EXPECT_GT(nearest[0], nearest[1]);
}

// The settled fill follows gravity: the same bed turned by 90 degrees about the drum's axis with
// gravity turned alike (along -x instead of -y) has the same fill fraction (it read 0.93 with
// gravity along -x, as if the bed filled the drum; 2026-12-17 walkthrough). With gravity along
// the axis, or without a drum, there is no bed surface: NaN (null in summary.json).
TEST(Fill, TheSettledFillFractionFollowsGravity) {
  Scene scene = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml");
  const int count = static_cast<int>(tablets_for_fill(scene));
  const TabletSet t = make_random_fill(scene, count, 1);
  const Model down_y = compile_model(scene, t.radius, 1e-4);
  const double along_y = bed_fill_fraction(down_y, make_state(t));
  EXPECT_GT(along_y, 0.3);  // the fill's lattice, looser than the settled bed (0.36)
  EXPECT_LT(along_y, 0.8);
  TabletSet turned = t;  // (x, y) -> (y, -x): the bed's bottom (-y) goes to -x
  for (int i = 0; i < count; ++i) {
    turned.pos[3 * i] = t.pos[3 * i + 1];
    turned.pos[3 * i + 1] = -t.pos[3 * i];
  }
  scene.world.gravity = {-9.81, 0, 0};
  EXPECT_NEAR(bed_fill_fraction(compile_model(scene, t.radius, 1e-4), make_state(turned)), along_y,
              1e-12);
  scene.world.gravity = {0, 0, -9.81};
  EXPECT_TRUE(std::isnan(bed_fill_fraction(compile_model(scene, t.radius, 1e-4), make_state(t))));
  scene.world.gravity = {0, -9.81, 0};
  scene.drum.enabled = false;
  EXPECT_TRUE(std::isnan(bed_fill_fraction(compile_model(scene, t.radius, 1e-4), make_state(t))));
}

// A size spread sizes the lattices by the largest tablet (mean + 2 sigma), so they hold (r_mean
// / r_max)^3 as many: with diameter_std = 0.8 mm (20 %) no lattice holds the 911 tablets of fill
// 0.3 (648 places on the tightest), which used to be refused. They are placed by their own sizes
// instead (random sequential addition from the bottom up): every pair keeps a gap of at least
// 0.02 r_max (|x_i - x_j| >= r_i + r_j + 0.02 r_max), every tablet that gap inside the drum's
// cylinder and ends, the radii are those drawn (a spread, within +-2 sigma), the same seed gives
// the same fill and another seed another one; sizes are mixed through the bed (not sorted by
// height); and the bed settles to rest. Fill 0.6 with a
// 10 % spread (1,822 tablets) is more than random addition holds (~1,330): refused, saying so.
TEST(Fill, ASizeSpreadNoLatticeHoldsIsPlacedBySize) {
  const Scene scene = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                                 {"tablets.diameter_std=0.0008", "simulation.settle=0.3"});
  const int count = static_cast<int>(tablets_for_fill(scene));
  ASSERT_EQ(count, 911);
  const TabletSet t = make_random_fill(scene, count, 1);
  ASSERT_EQ(static_cast<int>(t.radius.size()), count);
  const double r_mean = 0.5 * scene.tablets.diameter, r_sd = 0.5 * scene.tablets.diameter_std;
  const double r_max = *std::max_element(t.radius.begin(), t.radius.end());
  const double r_min = *std::min_element(t.radius.begin(), t.radius.end());
  EXPECT_LE(r_max, r_mean + 2 * r_sd);
  EXPECT_GE(r_min, r_mean - 2 * r_sd);
  EXPECT_GT(r_max - r_min, 2 * r_sd);
  const double gap = 0.02 * r_max * (1 - 1e-12);
  double worst = 1e300;
  for (int i = 0; i < count; ++i) {
    const Vec3 xi{t.pos[3 * i], t.pos[3 * i + 1], t.pos[3 * i + 2]};
    EXPECT_LE(std::hypot(xi.x, xi.y) + t.radius[i] + gap, 0.5 * scene.drum.diameter) << i;
    EXPECT_LE(std::abs(xi.z) + t.radius[i] + gap, 0.5 * scene.drum.length) << i;
    for (int j = i + 1; j < count; ++j) {
      const Vec3 d = Vec3{t.pos[3 * j], t.pos[3 * j + 1], t.pos[3 * j + 2]} - xi;
      worst = std::min(worst, std::sqrt(dot(d, d)) - t.radius[i] - t.radius[j]);
    }
  }
  EXPECT_GE(worst, gap);
  // Sizes mixed through the bed, not sorted by height: |corr(r, y)| < 0.2 (measured -0.08; the
  // fill grown from the bottom gave -0.68).
  double mr = 0, my = 0;
  for (int i = 0; i < count; ++i) mr += t.radius[i] / count, my += t.pos[3 * i + 1] / count;
  double sry = 0, srr = 0, syy = 0;
  for (int i = 0; i < count; ++i) {
    const double dr = t.radius[i] - mr, dy = t.pos[3 * i + 1] - my;
    sry += dr * dy, srr += dr * dr, syy += dy * dy;
  }
  EXPECT_LT(std::abs(sry / std::sqrt(srr * syy)), 0.2);
  const TabletSet again = make_random_fill(scene, count, 1), other = make_random_fill(scene, count, 2);
  EXPECT_EQ(again.pos, t.pos);
  EXPECT_NE(other.pos, t.pos);
  const Prepared p = prepare(scene);
  EXPECT_TRUE(p.settle.at_rest);
  EXPECT_LT(p.settle.max_overlap_ratio, 0.5);

  const Scene dense = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                                 {"tablets.diameter_std=0.0004", "tablets.fill=0.6"});
  try {
    make_random_fill(dense, static_cast<int>(tablets_for_fill(dense)), 1);
    ADD_FAILURE() << "1822 tablets of a 10 % spread were placed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("placing them by their own sizes found room for"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace drumsim
