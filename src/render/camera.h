// Cameras, as plain matrices (OpenGL conventions: column-major, right-handed view space looking
// down -z, NDC depth in [-1, 1]). Pure CPU so tests can predict where a tablet lands.
//   end      orthographic, looking along -z from the +z end: the paper's cross-section, drum
//            turning counter-clockwise, the bed climbing the right-hand wall
//   oblique  perspective three-quarter view into the open front end, from above-left
//   nozzle   orthographic, from the spray nozzle along the spray direction (what the spray
//            sees, the parallel projection alpha is defined on); image up = uphill
#pragma once
#include <array>

#include "core/vec3.h"
#include "render/render_input.h"

namespace drumsim {

struct Mat4 {
  std::array<double, 16> m{};  // column-major: m[col * 4 + row]
  static Mat4 identity();
  double& operator()(int row, int col) { return m[col * 4 + row]; }
  double operator()(int row, int col) const { return m[col * 4 + row]; }
  Mat4 operator*(const Mat4& o) const;
  std::array<float, 16> as_float() const;
};

Mat4 look_at(const Vec3& eye, const Vec3& target, const Vec3& up);
Mat4 perspective(double vfov_rad, double aspect, double near, double far);
Mat4 orthographic(double half_width, double half_height, double near, double far);

struct Camera {
  Mat4 view, proj;
  bool orthographic = true;
  Vec3 eye, forward, up, right;  // world frame; forward = viewing direction
};

// Pixel position of a world point: x to the right, y down from the top-left corner, in pixel
// units (pixel (i, j) covers [i, i+1) x [j, j+1)); depth in [0, 1] when inside the frustum.
struct Projected {
  double x = 0, y = 0, depth = 0;
  bool visible = false;  // inside the view volume
};

Camera make_camera(RenderCamera kind, const RenderDrum& drum, const SprayZoneView& spray,
                   double aspect);
Projected project(const Camera& cam, const Vec3& p, int width, int height);

// The spray zone the nozzle camera uses when none is given: straight down onto the drum centre.
SprayZoneView fallback_spray_zone(const RenderDrum& drum);

}  // namespace drumsim
