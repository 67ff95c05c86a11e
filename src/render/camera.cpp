#include "render/camera.h"

#include <algorithm>
#include <cmath>

namespace drumsim {

Mat4 Mat4::identity() {
  Mat4 r;
  for (int k = 0; k < 4; ++k) r(k, k) = 1;
  return r;
}

Mat4 Mat4::operator*(const Mat4& o) const {
  Mat4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += (*this)(i, k) * o(k, j);
      r(i, j) = s;
    }
  return r;
}

std::array<float, 16> Mat4::as_float() const {
  std::array<float, 16> f{};
  for (int k = 0; k < 16; ++k) f[k] = static_cast<float>(m[k]);
  return f;
}

Mat4 look_at(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = normalized(target - eye);
  const Vec3 r = normalized(cross(f, up));
  const Vec3 u = cross(r, f);
  Mat4 v = Mat4::identity();
  v(0, 0) = r.x, v(0, 1) = r.y, v(0, 2) = r.z, v(0, 3) = -dot(r, eye);
  v(1, 0) = u.x, v(1, 1) = u.y, v(1, 2) = u.z, v(1, 3) = -dot(u, eye);
  v(2, 0) = -f.x, v(2, 1) = -f.y, v(2, 2) = -f.z, v(2, 3) = dot(f, eye);
  return v;
}

Mat4 perspective(double vfov, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(vfov / 2);
  Mat4 p;
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2 * f * n / (f - n);
  p(3, 2) = -1;
  return p;
}

Mat4 orthographic(double hw, double hh, double n, double f) {
  Mat4 p = Mat4::identity();
  p(0, 0) = 1 / hw;
  p(1, 1) = 1 / hh;
  p(2, 2) = -2 / (f - n);
  p(2, 3) = -(f + n) / (f - n);
  return p;
}

SprayZoneView fallback_spray_zone(const RenderDrum& drum) {
  return {true, {0, 0, 0}, {0, -1, 0}, drum.radius};
}

namespace {

// Sets the view matrix and the camera's frame vectors from eye / target / up.
void frame_view(Camera& c, const Vec3& eye, const Vec3& target, const Vec3& up) {
  c.eye = eye;
  c.view = look_at(eye, target, up);
  c.forward = normalized(target - eye);
  c.right = normalized(cross(c.forward, up));
  c.up = cross(c.right, c.forward);
}

}  // namespace

Camera make_camera(RenderCamera kind, const RenderDrum& drum, const SprayZoneView& spray_in,
                   double aspect) {
  const double R = drum.radius, L2 = drum.half_length;
  const double bound = 1.05 * std::sqrt(R * R + L2 * L2);  // bounding sphere of the drum
  Camera c;
  switch (kind) {
    case RenderCamera::kEnd: {
      frame_view(c, {0, 0, L2 + 3 * R}, {0, 0, 0}, {0, 1, 0});
      const double hh = std::max(1.08 * R, 1.08 * R / aspect);
      const double zc = L2 + 3 * R;
      c.proj = orthographic(hh * aspect, hh, zc - bound, zc + bound);
      c.orthographic = true;
      break;
    }
    case RenderCamera::kOblique: {
      const double vfov = 36.0 * M_PI / 180.0;
      const Vec3 target{0.0, -0.05 * R, -0.15 * L2};
      const Vec3 dir = normalized(Vec3{-0.40, 0.50, 1.0});
      // Far enough that the bounding sphere fits the narrower field of view.
      const double half = std::min(vfov / 2, std::atan(std::tan(vfov / 2) * aspect));
      const double dist = 1.08 * bound / std::sin(half);
      frame_view(c, target + dir * dist, target, {0, 1, 0});
      c.proj =
          perspective(vfov, aspect, std::max(dist - 1.5 * bound, 0.05 * dist), dist + 1.5 * bound);
      c.orthographic = false;
      break;
    }
    case RenderCamera::kNozzle: {
      const SprayZoneView sp = spray_in.valid ? spray_in : fallback_spray_zone(drum);
      const Vec3 d = normalized(sp.direction);
      // Image right = the drum axis direction seen from the nozzle (image up = uphill for the
      // counter-clockwise drum); falls back to world x when the spray runs along the axis.
      Vec3 axis{0, 0, 1};
      if (std::abs(dot(axis, d)) > 0.95) axis = {1, 0, 0};
      const Vec3 right = normalized(axis - d * dot(axis, d));
      const Vec3 up = cross(right, d);
      const double dist = 2 * bound;
      frame_view(c, sp.center - d * dist, sp.center, up);
      const double hh = std::max(1.5 * sp.diameter, 1.5 * sp.diameter / aspect);
      const double zc = dot(Vec3{0, 0, 0} - c.eye, c.forward);
      c.proj = orthographic(hh * aspect, hh, std::min(zc - bound, 0.0), zc + bound);
      c.orthographic = true;
      break;
    }
  }
  return c;
}

Projected project(const Camera& cam, const Vec3& p, int width, int height) {
  const Mat4 vp = cam.proj * cam.view;
  const double in[4] = {p.x, p.y, p.z, 1.0};
  double out[4] = {0, 0, 0, 0};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) out[i] += vp(i, k) * in[k];
  Projected r;
  if (!(out[3] > 0)) return r;
  const double nx = out[0] / out[3], ny = out[1] / out[3], nz = out[2] / out[3];
  r.x = (nx + 1) * 0.5 * width;
  r.y = (1 - ny) * 0.5 * height;
  r.depth = (nz + 1) * 0.5;
  r.visible = std::abs(nx) <= 1 && std::abs(ny) <= 1 && std::abs(nz) <= 1;
  return r;
}

}  // namespace drumsim
