// A small built-in 5x7 bitmap font for the overlays (labels, colour-bar ticks): digits,
// lower-case letters (upper case is drawn as lower case) and a little punctuation. Unknown
// characters draw as a box.
#pragma once
#include <string_view>

#include "render/image.h"

namespace drumsim {

inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;

// Width and height in pixels of `text` drawn at integer `scale`.
int text_width(std::string_view text, int scale);
inline int text_height(int scale) { return kGlyphHeight * scale; }

// Draws `text` with its top-left corner at (x, y), with a one-pixel (x scale) dark outline so
// it reads on any background.
void draw_text(Image& img, int x, int y, std::string_view text, int scale, Rgb8 color,
               bool outline = true);

}  // namespace drumsim
