// PNG files through libpng, written atomically (temp file + rename, like io/atomic_file.h): a
// frame on disk is always complete. Failures throw RunError naming the file.
#pragma once
#include <string>

#include "render/image.h"

namespace drumsim {

// zlib level 0..9: 1-3 for frames during a run (fast), 9 for the gallery (small).
inline constexpr int kPngFastLevel = 2;
inline constexpr int kPngSmallLevel = 9;

void write_png(const std::string& path, const Image& image, int compression_level = kPngFastLevel);

// Reads an 8-bit RGB or RGBA PNG back (tests, tools); throws InputError.
Image read_png(const std::string& path);

}  // namespace drumsim
