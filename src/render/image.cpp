#include "render/image.h"

#include <algorithm>
#include <cmath>

namespace drumsim {

Image::Image(int w, int h, Rgb8 fill) : width(w), height(h), rgb(3 * std::size_t(w) * h) {
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill.r;
    rgb[i + 1] = fill.g;
    rgb[i + 2] = fill.b;
  }
}

void Image::set(int x, int y, Rgb8 c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  std::uint8_t* p = &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

void Image::blend(int x, int y, Rgb8 c, double a) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  a = std::clamp(a, 0.0, 1.0);
  std::uint8_t* p = &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
  const std::uint8_t src[3] = {c.r, c.g, c.b};
  for (int k = 0; k < 3; ++k)
    p[k] = static_cast<std::uint8_t>(std::lround(p[k] + a * (src[k] - p[k])));
}

void Image::fill_rect(int x0, int y0, int w, int h, Rgb8 c) {
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) set(x, y, c);
}

Image image_from_gl_rgba(const std::uint8_t* rgba, int width, int height) {
  Image img(width, height);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = rgba + 4 * static_cast<std::size_t>(height - 1 - y) * width;
    std::uint8_t* dst = &img.rgb[3 * static_cast<std::size_t>(y) * width];
    for (int x = 0; x < width; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  return img;
}

}  // namespace drumsim
