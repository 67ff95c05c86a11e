// MP4 from a numbered PNG sequence through the `ffmpeg` command, when it is installed (it is
// not a build dependency: the renderer only looks for it on PATH at run time).
#pragma once
#include <string>

namespace drumsim {

// Full path of the ffmpeg executable on PATH, or "" when there is none.
std::string find_ffmpeg();

// Encodes `pattern` (printf-style, e.g. "DIR/frame_%06d.png", numbered from 0) at `fps` into
// `out` (H.264, yuv420p; odd sizes are padded by one pixel), written atomically. Throws RunError
// when ffmpeg is missing or fails; ffmpeg's own output goes to `log_path`.
void encode_video(const std::string& pattern, double fps, const std::string& out,
                  const std::string& log_path);

}  // namespace drumsim
