// The renderer's CPU parts: cameras, colour maps, overlays, meshes, PNG files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "core/error.h"
#include "render/camera.h"
#include "render/color_map.h"
#include "render/meshes.h"
#include "render/overlay.h"
#include "render/png_writer.h"
#include "render/text.h"

namespace drumsim {
namespace {

namespace fs = std::filesystem;

TEST(Camera, EndViewLooksDownMinusZWithTheDrumCentred) {
  const RenderDrum drum;
  const Camera c = make_camera(RenderCamera::kEnd, drum, {}, 4.0 / 3.0);
  EXPECT_TRUE(c.orthographic);
  const Projected o = project(c, {0, 0, 0}, 800, 600);
  EXPECT_NEAR(o.x, 400, 1e-9);
  EXPECT_NEAR(o.y, 300, 1e-9);
  // +x right, +y up, z does not move a point (orthographic along the axis).
  EXPECT_GT(project(c, {0.01, 0, 0}, 800, 600).x, 400);
  EXPECT_LT(project(c, {0, 0.01, 0}, 800, 600).y, 300);
  EXPECT_NEAR(project(c, {0.01, 0.01, 0.02}, 800, 600).x,
              project(c, {0.01, 0.01, -0.02}, 800, 600).x, 1e-9);
  // The whole drum (radius R) is inside the picture.
  EXPECT_TRUE(project(c, {0, -0.03, 0.03}, 800, 600).visible);
  EXPECT_TRUE(project(c, {0, 0.03, -0.03}, 800, 600).visible);
}

TEST(Camera, ObliqueAndNozzleViewsHoldWhatTheyShouldShow) {
  const RenderDrum drum;
  const Camera ob = make_camera(RenderCamera::kOblique, drum, {}, 4.0 / 3.0);
  EXPECT_FALSE(ob.orthographic);
  // Both rims of the drum are in the picture.
  for (int k = 0; k < 24; ++k)
    for (double z : {-0.03, 0.03}) {
      const double a = k * M_PI / 12;
      EXPECT_TRUE(project(ob, {0.03 * std::cos(a), 0.03 * std::sin(a), z}, 800, 600).visible)
          << k * 15 << " deg, z = " << z;
    }
  // Nozzle: the spray centre in the middle, looking along the spray direction.
  const SprayZoneView sp{true, {0.004, -0.005, 0.0}, normalized(Vec3{0.44, -0.9, 0}), 0.016};
  const Camera nz = make_camera(RenderCamera::kNozzle, drum, sp, 4.0 / 3.0);
  const Projected c = project(nz, sp.center, 800, 600);
  EXPECT_NEAR(c.x, 400, 1e-6);
  EXPECT_NEAR(c.y, 300, 1e-6);
  EXPECT_NEAR(dot(nz.forward, sp.direction), 1.0, 1e-12);
  // Image right is the drum axis; up is uphill (towards +x for this tilted surface).
  EXPECT_NEAR(nz.right.z, 1.0, 1e-12);
  EXPECT_GT(nz.up.x, 0.8);
  // Without a spray zone: straight down onto the drum centre.
  const Camera fb = make_camera(RenderCamera::kNozzle, drum, {}, 1.0);
  EXPECT_NEAR(fb.forward.y, -1.0, 1e-12);
}

TEST(ColorMap, IdColoursAreStableAndVaried) {
  EXPECT_EQ(id_color(42), id_color(42));
  std::set<int> hues;
  for (int id = 0; id < 50; ++id) {
    const Rgb8 c = id_color(id);
    hues.insert((c.r / 64) * 16 + (c.g / 64) * 4 + c.b / 64);
  }
  EXPECT_GT(hues.size(), 15u);
}

TEST(ColorMap, ScalesAndMaps) {
  EXPECT_DOUBLE_EQ(nice_ceil(0.314), 0.5);
  EXPECT_DOUBLE_EQ(nice_ceil(2.0), 2.0);
  EXPECT_DOUBLE_EQ(nice_ceil(2.1), 2.5);
  EXPECT_DOUBLE_EQ(nice_ceil(7), 10);
  EXPECT_DOUBLE_EQ(nice_ceil(0), 1);
  // Coating starts near white (uncoated) and ends dark; clamped outside [0, 1].
  EXPECT_GT(coating_map(0).b, 200);
  EXPECT_LT(coating_map(1).b, 40);
  EXPECT_EQ(coating_map(-1), coating_map(0));
  EXPECT_EQ(sequential_map(2), sequential_map(1));
}

TEST(ColorMap, SpeedScaleComesFromTheSettingsOrTheData) {
  const int id[2] = {0, 1};
  const double pos[6] = {}, vel[6] = {0.1, 0, 0, 0.3, 0, 0}, r[2] = {0.002, 0.002};
  RenderInput in;
  in.frame = {0, 0, 2, id, pos, vel, nullptr, r};
  RenderSettings s;
  s.color = RenderColor::kSpeed;
  std::vector<float> rgb;
  ColorScale sc = tablet_colors(in, s, rgb);
  EXPECT_TRUE(sc.shown);
  EXPECT_DOUBLE_EQ(sc.hi, 0.5);
  s.speed_max = 0.3;
  sc = tablet_colors(in, s, rgb);
  EXPECT_DOUBLE_EQ(sc.hi, 0.3);
  const Rgb8 top = sequential_map(1);
  EXPECT_FLOAT_EQ(rgb[3], top.r / 255.0f);
  s.color = RenderColor::kId;
  EXPECT_FALSE(tablet_colors(in, s, rgb).shown);
}

TEST(Overlay, ColourBarAndTextDrawInsideTheImage) {
  Image img(400, 300, {0, 0, 0});
  draw_color_bar(img, {true, "speed [m/s]", 0, 0.5, sequential_map});
  draw_time_label(img, 1.25);
  int lit = 0;
  for (std::size_t i = 0; i < img.rgb.size(); ++i) lit += img.rgb[i] != 0;
  EXPECT_GT(lit, 1000);
  // The bar's top is the map's top colour, its bottom the map's bottom colour.
  const int s = overlay_scale(300), x = 400 - 10 * s - 4 * s;
  EXPECT_EQ(img.at(x, (300 - 150) / 2), sequential_map(1));
  EXPECT_EQ(img.at(x, (300 - 150) / 2 + 149), sequential_map(0));
  EXPECT_EQ(text_width("ab", 2), (2 * kGlyphAdvance - 1) * 2);
  EXPECT_EQ(format_tick(0.25), "0.25");
}

Vec3 load3(const float* p) { return {p[0], p[1], p[2]}; }

TEST(Meshes, WindingFollowsNormals) {
  // Every triangle is counter-clockwise seen from its normal side (culling depends on it).
  for (const Mesh& m : {drum_wall_mesh(0.03, 0.03, 32), disk_mesh(0.03, -0.03, 1, 32),
                        torus_mesh(0.03, 0.001, 0.03, 16, 8), tube_mesh(16)}) {
    ASSERT_EQ(m.vertices() % 3, 0);
    for (int t = 0; t < m.vertices(); t += 3) {
      auto v = [&](int k) { return load3(&m.data[6 * (t + k)]); };
      auto n = [&](int k) { return load3(&m.data[6 * (t + k) + 3]); };
      EXPECT_GE(dot(cross(v(1) - v(0), v(2) - v(0)), n(0) + n(1) + n(2)), 0);
    }
  }
  // The drum wall's normals point inwards.
  const Mesh w = drum_wall_mesh(0.03, 0.03, 8);
  EXPECT_LT(dot(load3(&w.data[0]), load3(&w.data[3])), 0);
}

TEST(Png, RoundTripsAtomicallyAndFailsCleanly) {
  const fs::path d = fs::temp_directory_path() / "drumsim_png_test";
  fs::remove_all(d);
  fs::create_directories(d);
  Image img(17, 9, {10, 20, 30});
  img.set(3, 4, {255, 0, 128});
  write_png((d / "a.png").string(), img, kPngFastLevel);
  EXPECT_FALSE(fs::exists(d / "a.png.tmp"));
  const Image back = read_png((d / "a.png").string());
  EXPECT_EQ(back.width, 17);
  EXPECT_EQ(back.height, 9);
  EXPECT_EQ(back.rgb, img.rgb);
  write_png((d / "b.png").string(), img, kPngSmallLevel);
  EXPECT_EQ(read_png((d / "b.png").string()).rgb, img.rgb);
  EXPECT_THROW(write_png((d / "missing" / "c.png").string(), img), RunError);
  EXPECT_FALSE(fs::exists(d / "missing"));
  EXPECT_THROW(read_png((d / "nothing.png").string()), InputError);
  fs::remove_all(d);
}

TEST(Image, FromGlFlipsRows) {
  const std::uint8_t rgba[2 * 1 * 4] = {1, 2, 3, 255, 4, 5, 6, 255};  // bottom row first
  const Image img = image_from_gl_rgba(rgba, 1, 2);
  EXPECT_EQ(img.at(0, 0), (Rgb8{4, 5, 6}));
  EXPECT_EQ(img.at(0, 1), (Rgb8{1, 2, 3}));
}

}  // namespace
}  // namespace drumsim
