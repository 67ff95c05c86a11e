#include "render/color_map.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace drumsim {
namespace {

struct Stop {
  double t, r, g, b;
};

template <std::size_t N>
Rgb8 piecewise(const Stop (&stops)[N], double t) {
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0);
  std::size_t k = 1;
  while (k + 1 < N && t > stops[k].t) ++k;
  const Stop& a = stops[k - 1];
  const Stop& b = stops[k];
  const double u = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
  auto ch = [&](double x, double y) {
    return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(x + u * (y - x), 0.0, 1.0)));
  };
  return {ch(a.r, b.r), ch(a.g, b.g), ch(a.b, b.b)};
}

Rgb8 hsv(double h, double s, double v) {
  const double c = v * s;
  const double hp = std::fmod(h, 1.0) * 6.0;
  const double x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1)
    r = c, g = x;
  else if (hp < 2)
    r = x, g = c;
  else if (hp < 3)
    g = c, b = x;
  else if (hp < 4)
    g = x, b = c;
  else if (hp < 5)
    r = x, b = c;
  else
    r = c, b = x;
  const double m = v - c;
  auto ch = [&](double y) { return static_cast<std::uint8_t>(std::lround(255.0 * (y + m))); };
  return {ch(r), ch(g), ch(b)};
}

std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

void put(std::vector<float>& rgb, int i, Rgb8 c) {
  rgb[3 * i] = c.r / 255.0f;
  rgb[3 * i + 1] = c.g / 255.0f;
  rgb[3 * i + 2] = c.b / 255.0f;
}

}  // namespace

Rgb8 uniform_color() { return {224, 222, 214}; }

Rgb8 id_color(int id) {
  const std::uint64_t h = mix64(static_cast<std::uint64_t>(static_cast<std::uint32_t>(id)) + 1);
  const double hue = static_cast<double>(h & 0xffff) / 65536.0;
  const double sat = 0.45 + 0.35 * static_cast<double>((h >> 16) & 0xff) / 255.0;
  const double val = 0.70 + 0.25 * static_cast<double>((h >> 24) & 0xff) / 255.0;
  return hsv(hue, sat, val);
}

Rgb8 sequential_map(double t) {
  static constexpr Stop kStops[] = {{0.00, 0.27, 0.17, 0.55},
                                    {0.25, 0.20, 0.38, 0.72},
                                    {0.50, 0.11, 0.60, 0.64},
                                    {0.75, 0.48, 0.80, 0.33},
                                    {1.00, 0.99, 0.89, 0.16}};
  return piecewise(kStops, t);
}

Rgb8 coating_map(double t) {
  static constexpr Stop kStops[] = {{0.00, 0.90, 0.89, 0.86},
                                    {0.15, 0.97, 0.83, 0.55},
                                    {0.50, 0.93, 0.50, 0.12},
                                    {1.00, 0.50, 0.16, 0.05}};
  return piecewise(kStops, t);
}

double nice_ceil(double x) {
  if (!(x > 0) || !std::isfinite(x)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= x * (1 - 1e-12)) return m * p;
  return 10 * p;
}

bool color_available(RenderColor mode, const RenderInput& in) {
  switch (mode) {
    case RenderColor::kAlpha:
      return in.scalars.alpha != nullptr || in.frame.n == 0;
    case RenderColor::kCoating:
      return in.scalars.coating != nullptr || in.frame.n == 0;
    case RenderColor::kSpeed:
      return in.frame.vel != nullptr || in.frame.n == 0;
    default:
      return true;
  }
}

ColorScale tablet_colors(const RenderInput& in, const RenderSettings& s, std::vector<float>& rgb) {
  const FrameView& f = in.frame;
  rgb.assign(3 * static_cast<std::size_t>(f.n), 0.0f);
  if (!color_available(s.color, in))
    throw std::invalid_argument(std::string("colour mode '") + color_name(s.color) +
                                "' needs data this frame does not have");
  ColorScale scale;
  switch (s.color) {
    case RenderColor::kUniform:
      for (int i = 0; i < f.n; ++i) put(rgb, i, uniform_color());
      break;
    case RenderColor::kId:
      for (int i = 0; i < f.n; ++i) put(rgb, i, id_color(f.id ? f.id[i] : i));
      break;
    case RenderColor::kAlpha:
      scale = {true, "alpha", 0.0, 1.0, sequential_map};
      for (int i = 0; i < f.n; ++i) put(rgb, i, sequential_map(in.scalars.alpha[i]));
      break;
    case RenderColor::kCoating: {
      double hi = s.coating_max;
      if (!(hi > 0)) {
        for (int i = 0; i < f.n; ++i) hi = std::max(hi, in.scalars.coating[i]);
        hi = nice_ceil(hi);
      }
      scale = {true, "surface time [s]", 0.0, hi, coating_map};
      for (int i = 0; i < f.n; ++i) put(rgb, i, coating_map(in.scalars.coating[i] / hi));
      break;
    }
    case RenderColor::kSpeed: {
      double hi = s.speed_max;
      if (!(hi > 0)) {
        for (int i = 0; i < f.n; ++i) hi = std::max(hi, norm(Vec3::load(&f.vel[3 * i])));
        hi = nice_ceil(hi);
      }
      scale = {true, "speed [m/s]", 0.0, hi, sequential_map};
      for (int i = 0; i < f.n; ++i)
        put(rgb, i, sequential_map(norm(Vec3::load(&f.vel[3 * i])) / hi));
      break;
    }
  }
  return scale;
}

}  // namespace drumsim
