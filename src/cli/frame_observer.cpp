#include "cli/frame_observer.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/blob.h"
#include "core/error.h"
#include "render/color_map.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "render/video.h"

namespace drumsim {
namespace {

using Clock = std::chrono::steady_clock;

class FrameObserver final : public RunObserver {
 public:
  FrameObserver(const Scene& scene, const std::string& dir, const JobOptions& o,
                ColoringSource coloring)
      : dir_(dir),
        interval_(scene.output.frame_interval),
        quiet_(o.quiet),
        video_(o.video),
        coloring_(std::move(coloring)),
        scene_spray_(spray_zone_from_scene(scene)) {
    settings_.width = scene.render.width;
    settings_.height = scene.render.height;
    settings_.camera = scene.render.camera;
    settings_.color = scene.render.color;
    const bool needs_analysis =
        settings_.color == RenderColor::kAlpha || settings_.color == RenderColor::kCoating;
    if (needs_analysis && !coloring_) {
      if (!quiet_)
        std::fprintf(stderr,
                     "drumsim: frames: colour '%s' needs the coating analysis (not "
                     "available); using 'id'\n",
                     color_name(settings_.color));
      settings_.color = RenderColor::kId;
    }
    // One speed scale for the whole run: twice the wall speed.
    settings_.speed_max =
        nice_ceil(2 * std::abs(scene.drum.rpm) * 2 * M_PI / 60 * scene.drum.diameter / 2);
  }

  double interval() const override { return interval_; }

  // Checkpoints: the frame counter, so a resumed run goes on numbering where it stopped (the
  // frames already written are complete files and stay).
  const char* name() const override { return "frames"; }
  bool can_checkpoint() const override { return true; }
  void save(BlobWriter& w) override { w.put(frames_); }
  void load(BlobReader& r) override { frames_ = r.get<int>(); }

  void on_start(const Model&, const State&) override {
    if (interval_ > 0) ensure_dir(dir_ + "/frames");
  }

  void on_sample(const Model& m, const State& s) override {
    char name[48];
    std::snprintf(name, sizeof name, "/frames/frame_%06d.png", frames_);
    if (draw_and_write(m, s, dir_ + name, kPngFastLevel)) ++frames_;
  }

  void on_finish(const Model& m, const State& s, const std::string&,
                 nlohmann::json& summary) override {
    const bool final_ok = draw_and_write(m, s, dir_ + "/final.png", kPngSmallLevel);
    summary["frames_written"] = frames_;
    summary["final_png"] = final_ok;
    summary["render_color"] = color_name(settings_.color);
    summary["render_camera"] = camera_name(settings_.camera);
    if (renders_ > 0) {
      summary["render_ms_per_frame"] = 1e3 * draw_s_ / renders_;
      summary["png_ms_per_frame"] = 1e3 * png_s_ / renders_;
    }
    if (video_ && frames_ > 0) {
      const std::string mp4 = dir_ + "/frames.mp4";
      encode_video(dir_ + "/frames/frame_%06d.png", std::clamp(1 / interval_, 1.0, 60.0), mp4,
                   dir_ + "/frames/ffmpeg.log");
      summary["video"] = "frames.mp4";
      if (!quiet_) std::fprintf(stderr, "drumsim: wrote %s\n", mp4.c_str());
    }
  }

 private:
  static void ensure_dir(const std::string& d) {
    ensure_output_dir(d);  // from cli/job.h; InputError when impossible
  }

  // Renders the state and writes it; false (with one warning) when the renderer is unusable,
  // so a broken OSMesa never stops a run. Write failures (disk full) do stop it.
  bool draw_and_write(const Model& m, const State& s, const std::string& path, int level) {
    if (failed_) return false;
    if (!renderer_) {
      try {
        renderer_ = std::make_unique<Renderer>(settings_.width, settings_.height);
      } catch (const RunError& e) {
        failed_ = true;
        std::fprintf(stderr, "drumsim: warning: no frames: %s\n", e.what());
        return false;
      }
    }
    RenderInput in;
    in.frame = view_of(m, s);
    in.drum = drum_of(m, s.drum_angle);
    in.spray = scene_spray_;
    if (coloring_) {
      const FrameColoring c = coloring_(m, s);
      in.scalars = c.scalars;
      if (c.spray.valid) in.spray = c.spray;
    }
    auto t0 = Clock::now();
    RenderSettings fs = settings_;
    if (!color_available(fs.color, in)) fs.color = RenderColor::kId;  // no analysis sample yet
    const Image img = renderer_->render(in, fs);
    draw_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
    t0 = Clock::now();
    write_png(path, img, level);
    png_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
    ++renders_;
    return true;
  }

  std::string dir_;
  double interval_;
  bool quiet_, video_;
  ColoringSource coloring_;
  SprayZoneView scene_spray_;
  RenderSettings settings_;
  std::unique_ptr<Renderer> renderer_;
  bool failed_ = false;
  int frames_ = 0, renders_ = 0;
  double draw_s_ = 0, png_s_ = 0;
};

}  // namespace

void check_video_request(const Scene& scene) {
  if (!(scene.output.frame_interval > 0))
    throw InputError(
        "--video needs frames: set output.frame_interval > 0 (e.g. --set "
        "output.frame_interval=0.04)");
  if (find_ffmpeg().empty())
    throw InputError(
        "--video needs the ffmpeg command, which is not installed (apt-get "
        "install ffmpeg); without --video the run writes the PNG frames alone");
}

std::unique_ptr<RunObserver> make_frame_observer(const Scene& scene, const std::string& dir,
                                                 const JobOptions& options,
                                                 ColoringSource coloring) {
  return std::make_unique<FrameObserver>(scene, dir, options, std::move(coloring));
}

}  // namespace drumsim
