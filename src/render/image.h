// An 8-bit RGB image, top row first: what the renderer returns and the PNG writer takes. The CPU
// overlays (text, colour bar) draw into it.
#pragma once
#include <cstdint>
#include <vector>

namespace drumsim {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  constexpr bool operator==(const Rgb8&) const = default;
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // (height x width x 3), row 0 = top

  Image() = default;
  Image(int w, int h, Rgb8 fill = {});
  Rgb8 at(int x, int y) const {
    const std::uint8_t* p = &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb8 c);              // ignores pixels outside the image
  void blend(int x, int y, Rgb8 c, double a);  // c over the pixel with opacity a in [0, 1]
  void fill_rect(int x0, int y0, int w, int h, Rgb8 c);
};

// Bottom-up RGBA rows (as OpenGL reads them) into a top-down RGB image.
Image image_from_gl_rgba(const std::uint8_t* rgba, int width, int height);

}  // namespace drumsim
