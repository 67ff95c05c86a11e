// Tablet colours for each colour mode, and the scale the colour bar shows. Pure CPU, no GL.
//   uniform  one off-white colour
//   id       a stable colour per tablet id (hash -> hue), the same in every frame and run
//   alpha    current surface ratio alpha in [0, 1], sequential map
//   coating  accumulated surface time [s]: white (uncoated) -> orange -> brown
//   speed    |v| [m/s], sequential map
#pragma once
#include <string>
#include <vector>

#include "render/image.h"
#include "render/render_input.h"

namespace drumsim {

using ColorMapFn = Rgb8 (*)(double);  // t in [0, 1] -> colour

// The colour bar of a quantitative mode.
struct ColorScale {
  bool shown = false;
  std::string label;  // e.g. "speed [m/s]"
  double lo = 0, hi = 1;
  ColorMapFn map = nullptr;
};

Rgb8 uniform_color();
Rgb8 id_color(int id);
Rgb8 sequential_map(double t);  // dark blue -> teal -> yellow (alpha, speed)
Rgb8 coating_map(double t);     // off-white -> orange -> brown (coating)

// The smallest of 1, 2, 2.5, 5 x 10^k that is >= x (x > 0); 1 for x <= 0.
double nice_ceil(double x);

// Colours of every tablet of `in.frame` (n x 3 floats in [0, 1]) for `s.color`, and the scale.
// Throws std::invalid_argument when the mode needs scalars (alpha, coating) that `in` lacks.
ColorScale tablet_colors(const RenderInput& in, const RenderSettings& s, std::vector<float>& rgb);

// Whether `in` can be drawn in `mode` (alpha / coating need their scalars; speed needs vel).
bool color_available(RenderColor mode, const RenderInput& in);

}  // namespace drumsim
