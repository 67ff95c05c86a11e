// CPU overlays drawn onto the read-back image: the colour bar with its scale (quantitative
// modes) and a time label. Sizes follow the image height (text scale 2 at 600 px).
#pragma once
#include <string>

#include "render/color_map.h"
#include "render/image.h"

namespace drumsim {

// Text scale (pixel size of one font cell) for an image of height h.
int overlay_scale(int height);

// A vertical colour bar at the right edge: title above, lo / mid / hi ticks to its left.
void draw_color_bar(Image& img, const ColorScale& scale);

// "t = 1.25 s" in the top-left corner.
void draw_time_label(Image& img, double t);

// "%.3g"-style number for tick labels.
std::string format_tick(double v);

}  // namespace drumsim
