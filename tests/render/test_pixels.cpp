// Pixel tests on hand-built states: where a tablet, the spray circle and the drum land in the
// image, against the camera's own projection. Small images (200 x 150) keep them fast.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "render/camera.h"
#include "render/color_map.h"
#include "render/renderer.h"

namespace drumsim {
namespace {

constexpr int kW = 200, kH = 150;

// One renderer for the whole suite, created with no display (OSMesa never needs one).
class Pixels : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
    renderer_ = std::make_unique<Renderer>(kW, kH, 4);
  }
  static void TearDownTestSuite() { renderer_.reset(); }
  static std::unique_ptr<Renderer> renderer_;
};
std::unique_ptr<Renderer> Pixels::renderer_;

// A hand-built frame (owns its arrays).
struct Bed {
  std::vector<int> id;
  std::vector<double> pos, vel, radius;
  void add(int i, Vec3 p, double r, Vec3 v = {}) {
    id.push_back(i);
    pos.insert(pos.end(), {p.x, p.y, p.z});
    vel.insert(vel.end(), {v.x, v.y, v.z});
    radius.push_back(r);
  }
  FrameView view(double t = 0) const {
    return {t,       0.0,          static_cast<int>(id.size()), id.data(), pos.data(), vel.data(),
            nullptr, radius.data()};
  }
};

RenderSettings settings(RenderCamera cam, RenderColor col) {
  RenderSettings s;
  s.width = kW;
  s.height = kH;
  s.camera = cam;
  s.color = col;
  s.overlay = false;
  return s;
}

RenderDrum no_drum() {
  RenderDrum d;
  d.enabled = false;
  return d;
}

int count_not(const Image& img, Rgb8 c) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += !(img.at(x, y) == c);
  return n;
}

// Pixel size of the drum's length scale in an image of height kH for `cam` (px per metre) at
// the world point p: from the projection of p and p + 1 mm along the camera's up vector.
double px_per_m(const Camera& cam, const Vec3& p) {
  const Projected a = project(cam, p, kW, kH), b = project(cam, p + cam.up * 1e-3, kW, kH);
  return std::hypot(a.x - b.x, a.y - b.y) / 1e-3;
}

// One tablet at a known place: its colour (shaded, same hue) where the camera projects its
// centre, exact background a few pixels outside its projected radius, and about pi r^2 pixels.
void expect_single_tablet(Renderer& r, RenderCamera camera) {
  Bed bed;
  const Vec3 p{0.010, -0.006, 0.004};
  const double radius = 0.005;
  bed.add(7, p, radius);
  RenderInput in;
  in.frame = bed.view();
  in.drum = no_drum();
  const RenderSettings s = settings(camera, RenderColor::kId);
  const Image img = r.render(in, s);
  const Camera cam = make_camera(camera, in.drum, in.spray, double(kW) / kH);
  const Projected c = project(cam, p, kW, kH);
  ASSERT_TRUE(c.visible);
  const double rp = radius * px_per_m(cam, p);
  ASSERT_GT(rp, 5.0) << "tablet too small in the test image";

  // The centre pixel: the tablet's id colour times one lighting factor (the same hue).
  const Rgb8 base = id_color(7), got = img.at(int(c.x), int(c.y));
  const double f[3] = {got.r / double(base.r), got.g / double(base.g), got.b / double(base.b)};
  EXPECT_GT(f[0], 0.55);
  EXPECT_LT(f[0], 1.05);
  EXPECT_NEAR(f[1], f[0], 0.06) << "hue changed";
  EXPECT_NEAR(f[2], f[0], 0.06) << "hue changed";

  // Background just outside the silhouette in eight directions, and far away.
  for (int k = 0; k < 8; ++k) {
    const double a = k * M_PI / 4;
    const int x = int(std::floor(c.x + (rp + 3) * std::cos(a)));
    const int y = int(std::floor(c.y + (rp + 3) * std::sin(a)));
    EXPECT_EQ(img.at(x, y), kBackground) << "at angle " << k * 45 << " deg";
  }
  EXPECT_EQ(img.at(2, 2), kBackground);
  EXPECT_EQ(img.at(kW - 3, kH - 3), kBackground);
  // Covered area within 15 % of the projected disk.
  const double area = M_PI * rp * rp;
  EXPECT_NEAR(count_not(img, kBackground), area, 0.15 * area);
}

TEST_F(Pixels, TabletAppearsWhereTheEndCameraProjectsIt) {
  expect_single_tablet(*renderer_, RenderCamera::kEnd);
}

TEST_F(Pixels, TabletAppearsWhereTheObliqueCameraProjectsIt) {
  expect_single_tablet(*renderer_, RenderCamera::kOblique);
}

TEST_F(Pixels, EndViewPutsPlusXRightAndPlusYUp) {
  Bed bed;
  bed.add(0, {0.015, 0, 0}, 0.003);
  RenderInput in;
  in.frame = bed.view();
  in.drum = no_drum();
  const Image img = renderer_->render(in, settings(RenderCamera::kEnd, RenderColor::kUniform));
  // Drum radius 30 mm fills 1.08 of the half height: x = 15 mm lands right of centre.
  const double px = (kH / 2.0) / (1.08 * 0.03);
  EXPECT_NE(img.at(int(kW / 2 + 0.015 * px), kH / 2), kBackground);
  EXPECT_EQ(img.at(int(kW / 2 - 0.015 * px), kH / 2), kBackground);
}

TEST_F(Pixels, SprayCircleAppearsWhereExpectedFromTheNozzle) {
  RenderInput in;
  in.drum = no_drum();
  in.spray = {true, {0.0, -0.01, 0.0}, {0, -1, 0}, 0.016};
  const Image img = renderer_->render(in, settings(RenderCamera::kNozzle, RenderColor::kId));
  // The nozzle camera frames 3 spray diameters over the image height, circle in the middle.
  const double rp = 0.5 * kH / 3.0;
  const int cx = kW / 2, cy = kH / 2;
  auto blue = [](Rgb8 c) { return c.b > c.r + 20 && c.b > c.g; };
  EXPECT_TRUE(blue(img.at(cx, cy))) << "centre";
  EXPECT_TRUE(blue(img.at(cx + int(0.5 * rp), cy))) << "inside";
  EXPECT_TRUE(blue(img.at(cx, cy - int(0.965 * rp)))) << "rim";
  // The rim is more opaque than the disk.
  EXPECT_GT(img.at(cx, cy - int(0.965 * rp)).b, img.at(cx, cy).b);
  EXPECT_EQ(img.at(cx + int(1.2 * rp), cy), kBackground) << "outside";
  EXPECT_EQ(img.at(cx, cy + int(1.2 * rp)), kBackground) << "outside";
}

TEST_F(Pixels, SprayZoneTintsTheTabletItFallsOn) {
  Bed bed;
  bed.add(3, {0.0, -0.012, 0.0}, 0.003);    // under the circle
  bed.add(4, {0.020, -0.012, 0.0}, 0.003);  // beside it
  RenderInput in;
  in.frame = bed.view();
  in.drum = no_drum();
  in.spray = {true, {0.0, -0.01, 0.0}, {0, -1, 0}, 0.008};
  const RenderSettings s = settings(RenderCamera::kEnd, RenderColor::kUniform);
  const Image img = renderer_->render(in, s);
  const Camera cam = make_camera(s.camera, in.drum, in.spray, double(kW) / kH);
  const Projected a = project(cam, {0.0, -0.012 + 0.002, 0.0}, kW, kH);
  const Projected b = project(cam, {0.020, -0.012 + 0.002, 0.0}, kW, kH);
  const Rgb8 hit = img.at(int(a.x), int(a.y)), dry = img.at(int(b.x), int(b.y));
  EXPECT_GT(hit.b - hit.r, 30) << "sprayed tablet is not tinted";
  EXPECT_LT(std::abs(dry.b - dry.r), 25) << "unsprayed tablet is tinted";
}

TEST_F(Pixels, EmptyDrumRendersOnlyTheDrum) {
  RenderInput in;  // no tablets; default drum: R = 30 mm, L = 60 mm, end walls
  const Image img = renderer_->render(in, settings(RenderCamera::kEnd, RenderColor::kUniform));
  // Inside the rim: the back end wall (grey, lit, not background); outside: background.
  const Rgb8 wall = img.at(kW / 2, kH / 2);
  EXPECT_NE(wall, kBackground);
  EXPECT_LT(std::abs(wall.r - wall.b), 30) << "end wall is grey";
  EXPECT_EQ(img.at(3, 3), kBackground);
  EXPECT_EQ(img.at(kW - 4, kH / 2), kBackground);
  // Grey everywhere: no tablet colours anywhere.
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const Rgb8 c = img.at(x, y);
      ASSERT_LT(std::abs(c.r - c.b), 30) << "coloured pixel at " << x << "," << y;
    }
  // The rim: a light ring at radius R in the end view (half height / 1.08 per R).
  const int rim_x = kW / 2 + int(std::lround((kH / 2.0) / 1.08));
  int brightest = 0;
  for (int x = rim_x - 2; x <= rim_x + 2; ++x)
    brightest = std::max<int>(brightest, img.at(x, kH / 2).g);
  EXPECT_GT(brightest, wall.g + 40);
  // Colour mode is irrelevant without tablets.
  EXPECT_EQ(renderer_->render(in, settings(RenderCamera::kEnd, RenderColor::kId)).rgb, img.rgb);
}

TEST_F(Pixels, SameStateRendersBitIdenticallyTwiceAndInAFreshContext) {
  Bed bed;
  std::uint32_t seed = 12345;
  auto uni = [&] { return (seed = seed * 1664525u + 1013904223u) / 4294967296.0; };
  for (int i = 0; i < 300; ++i)
    bed.add(i, {0.05 * (uni() - 0.5), -0.025 * uni(), 0.05 * (uni() - 0.5)}, 0.002,
            {0.1 * uni(), 0, 0});
  RenderInput in;
  in.frame = bed.view(1.5);
  in.spray = {true, {0.0, -0.005, 0.0}, normalized(Vec3{0.4, -1, 0}), 0.016};
  for (RenderCamera cam : {RenderCamera::kEnd, RenderCamera::kOblique, RenderCamera::kNozzle}) {
    RenderSettings s = settings(cam, RenderColor::kSpeed);
    s.overlay = true;
    const Image a = renderer_->render(in, s);
    const Image b = renderer_->render(in, s);
    EXPECT_EQ(a.rgb, b.rgb) << camera_name(cam);
    if (cam == RenderCamera::kOblique) {
      Renderer fresh(kW, kH, 4);
      EXPECT_EQ(fresh.render(in, s).rgb, a.rgb) << "fresh context";
    }
  }
}

TEST_F(Pixels, SizeChangesBetweenFramesAreHonoured) {
  RenderInput in;
  RenderSettings s = settings(RenderCamera::kOblique, RenderColor::kId);
  s.width = 64;
  s.height = 48;
  const Image small = renderer_->render(in, s);
  EXPECT_EQ(small.width, 64);
  EXPECT_EQ(small.height, 48);
  EXPECT_EQ(renderer_->render(in, settings(RenderCamera::kEnd, RenderColor::kId)).width, kW);
}

TEST_F(Pixels, ColourModeWithoutItsDataThrows) {
  Bed bed;
  bed.add(0, {0, 0, 0}, 0.002);
  RenderInput in;
  in.frame = bed.view();
  EXPECT_THROW(renderer_->render(in, settings(RenderCamera::kEnd, RenderColor::kCoating)),
               std::invalid_argument);
  const double coating[1] = {2.0}, alpha[1] = {0.7};
  in.scalars.coating = coating;
  in.scalars.alpha = alpha;
  EXPECT_NO_THROW(renderer_->render(in, settings(RenderCamera::kEnd, RenderColor::kCoating)));
  EXPECT_NO_THROW(renderer_->render(in, settings(RenderCamera::kEnd, RenderColor::kAlpha)));
}

}  // namespace
}  // namespace drumsim
