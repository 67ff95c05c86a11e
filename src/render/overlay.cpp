#include "render/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/text.h"

namespace drumsim {
namespace {
constexpr Rgb8 kTextColor{235, 236, 240};

// Darkens [x0, x0 + w) x [y0, y0 + h) (clipped): the labels' backing, so they read over white
// tablets too (the colour bar's title and ticks were white on white in the nozzle view).
void shade_rect(Image& img, int x0, int y0, int w, int h) {
  const int x1 = std::min(img.width, x0 + w), y1 = std::min(img.height, y0 + h);
  for (int y = std::max(0, y0); y < y1; ++y)
    for (int x = std::max(0, x0); x < x1; ++x) img.blend(x, y, {12, 13, 16}, 0.6);
}
}  // namespace

int overlay_scale(int height) { return std::max(1, static_cast<int>(std::lround(height / 300.0))); }

std::string format_tick(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

void draw_color_bar(Image& img, const ColorScale& scale) {
  if (!scale.shown || !scale.map) return;
  const int s = overlay_scale(img.height);
  const int bar_w = 8 * s, bar_h = img.height / 2;
  const int margin = 10 * s;
  const int x0 = img.width - margin - bar_w;
  const int y0 = (img.height - bar_h) / 2;
  // Title, right-aligned above the bar, on a dark backing (as the tick labels below).
  const int title_w = text_width(scale.label, s);
  const int title_x = std::max(2, img.width - margin - title_w);
  const int title_y = y0 - text_height(s) - 4 * s;
  shade_rect(img, title_x - 2 * s, title_y - 2 * s, title_w + 4 * s, text_height(s) + 4 * s);
  draw_text(img, title_x, title_y, scale.label, s, kTextColor);
  // The bar: hi at the top, with a dark frame.
  img.fill_rect(x0 - s, y0 - s, bar_w + 2 * s, bar_h + 2 * s, {12, 13, 16});
  for (int y = 0; y < bar_h; ++y) {
    const Rgb8 c = scale.map(1.0 - static_cast<double>(y) / std::max(1, bar_h - 1));
    img.fill_rect(x0, y0 + y, bar_w, 1, c);
  }
  // Ticks at hi, mid, lo: a short mark and the value to the left.
  for (int k = 0; k <= 2; ++k) {
    const double v = scale.hi + (scale.lo - scale.hi) * k / 2.0;
    const int y = y0 + (bar_h - 1) * k / 2;
    img.fill_rect(x0 - 4 * s, y, 3 * s, s, kTextColor);
    const std::string label = format_tick(v);
    const int lx = x0 - 6 * s - text_width(label, s), ly = y - text_height(s) / 2;
    shade_rect(img, lx - 2 * s, ly - 2 * s, text_width(label, s) + 4 * s, text_height(s) + 4 * s);
    draw_text(img, lx, ly, label, s, kTextColor);
  }
}

void draw_time_label(Image& img, double t) {
  const int s = overlay_scale(img.height);
  char buf[48];
  std::snprintf(buf, sizeof buf, "t = %.2f s", t);
  shade_rect(img, 5 * s, 5 * s, text_width(buf, s) + 6 * s, text_height(s) + 6 * s);
  draw_text(img, 8 * s, 8 * s, buf, s, kTextColor);
}

}  // namespace drumsim
