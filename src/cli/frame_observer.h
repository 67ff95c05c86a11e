// PNG frames during a run: DIR/frames/frame_000123.png every output.frame_interval (none when
// it is 0), and always a final snapshot DIR/final.png; with --video, DIR/frames.mp4 through
// the ffmpeg command. One OSMesa context for the whole run. Built only with the renderer.
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "cli/job.h"
#include "render/render_input.h"
#include "sim/runner.h"

namespace drumsim {

// What the coating analysis knows about the current state, for colouring: per-tablet alpha and
// accumulated surface time (indexed like the State, null when unknown) and the spray zone.
struct FrameColoring {
  TabletScalars scalars;
  SprayZoneView spray;
};
// Called at each frame after the analysis has seen the same state. Empty = no analysis: the
// alpha / coating modes fall back to id, the spray zone comes from the scene when it fixes it.
using ColoringSource = std::function<FrameColoring(const Model&, const State&)>;

// Checks before a run that --video can work: output.frame_interval > 0 and ffmpeg on PATH.
// Throws InputError otherwise.
void check_video_request(const Scene& scene);

std::unique_ptr<RunObserver> make_frame_observer(const Scene& scene, const std::string& dir,
                                                 const JobOptions& options,
                                                 ColoringSource coloring = {});

}  // namespace drumsim
