// A short drum run of the default scene: the bed lifts on the rising side and forms an inclined
// free surface (the dynamic angle of repose of this material is ~25-30 deg).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "backends/backend.h"
#include "io/scene_io.h"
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
