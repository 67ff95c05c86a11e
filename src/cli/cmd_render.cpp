// `drumsim render RUN_DIR|TRAJECTORY`: PNG snapshots of a saved run, headless (OSMesa).
//   --time T    the saved frame nearest to T (default: the last one)
//   --all       every saved frame into a directory (and --video: an MP4 through ffmpeg)
// The drum comes from the run's scene.resolved.toml (or --scene); camera, colour and size from
// its [render] table unless given here. Built only with the renderer (DRUMSIM_HAVE_RENDER).
#ifdef DRUMSIM_HAVE_RENDER
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

#include "analysis/coating_analysis.h"
#include "cli/commands.h"
#include "cli/job.h"
#include "core/error.h"
#include "io/scene_io.h"
#include "io/tablet_csv.h"
#include "render/color_map.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "render/video.h"

namespace drumsim {
namespace {

// Ctrl-C (SIGINT, SIGTERM) during --all: stop after the frame being drawn (render --all drew
// all 161 frames of a run and exited 0, 2026-12-17 audit); the frames written go again.
std::atomic<bool> g_render_stop{false};
extern "C" void on_render_signal(int) { g_render_stop.store(true); }

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct RenderArgs {
  std::string input, scene, camera, color, size, out;
  std::vector<std::string> sets;
  double time = NAN;
  bool all = false, video = false, quiet = false;
  int samples = 4;
  int png_level = -1;
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// "800x600" -> (800, 600).
void parse_size(const std::string& s, int& w, int& h) {
  int a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X') ||
      a < 16 || b < 16 || a > 8192 || b > 8192)
    throw InputError("--size: expected WxH with 16..8192 pixels each, got '" + s + "'");
  w = a;
  h = b;
}

// Colouring data from the coating analysis (per-tablet alpha and accumulated surface time, and
// the spray zone), replayed over the saved frames in order: the values at a frame are those
// the analysis has after seeing every saved frame up to it. A trajectory is coarser than the
// run's analysis samples (output.trajectory_interval vs sample_interval), so the replayed
// surface times are approximate; the run's own tablets.csv has the exact final ones.
struct Coloring {
  std::vector<double> alpha, coating;
  SprayZoneView spray;
};

class AnalysisReplay {
 public:
  explicit AnalysisReplay(const Scene& scene) : engine_(scene) {}
  void feed(const Frame& f) {
    engine_.add_frame(f.view());
    current_.alpha = engine_.alpha();
    current_.coating = engine_.surface_time();
    const SprayZone& z = engine_.spray_zone();
    current_.spray = z.valid ? SprayZoneView{true, z.center, z.direction, 2 * z.radius}
                             : SprayZoneView{};
  }
  const Coloring& current() const { return current_; }

 private:
  CoatingAnalysis engine_;
  Coloring current_;
};

// Settings from the scene's [render] table and the command line. A colour mode that needs the
// analysis falls back to `id` when it only came from the scene, and is an error when asked for.
RenderSettings resolve_settings(const Scene& scene, const RenderArgs& a, bool have_analysis) {
  RenderSettings s;
  s.width = scene.render.width;
  s.height = scene.render.height;
  s.camera = scene.render.camera;
  s.color = scene.render.color;
  if (!a.camera.empty() && !parse_camera(a.camera, s.camera))
    throw InputError("--camera: expected end, oblique or nozzle, got '" + a.camera + "'");
  if (!a.color.empty() && !parse_color(a.color, s.color))
    throw InputError("--color: expected uniform, id, alpha, coating or speed, got '" + a.color +
                     "'");
  if (!a.size.empty()) parse_size(a.size, s.width, s.height);
  const bool needs_analysis = s.color == RenderColor::kAlpha || s.color == RenderColor::kCoating;
  if (needs_analysis && !have_analysis) {
    if (!a.color.empty())
      throw InputError(std::string("--color ") + color_name(s.color) +
                       ": needs the coating analysis, which this build does not have yet "
                       "(use uniform, id or speed)");
    if (!a.quiet)
      std::fprintf(stderr,
                   "drumsim: colour '%s' needs the coating analysis (not available); "
                   "using 'id'\n",
                   color_name(s.color));
    s.color = RenderColor::kId;
  }
  return s;
}

// Renders one frame with the analysis's colouring at that frame.
Image render_frame(Renderer& r, const Scene& scene, const Frame& f, const Coloring& c,
                   const RenderSettings& s, double speed_max) {
  RenderInput in;
  in.frame = f.view();
  in.drum = drum_from_scene(scene);
  in.spray = c.spray.valid ? c.spray : spray_zone_from_scene(scene);
  if (c.alpha.size() == static_cast<std::size_t>(in.frame.n)) {
    in.scalars.alpha = c.alpha.data();
    in.scalars.coating = c.coating.data();
  }
  RenderSettings fs = s;
  fs.speed_max = speed_max;
  return r.render(in, fs);
}

int run_render(const RenderArgs& a) {
  // Where the trajectory and the scene are.
  fs::path traj = a.input, dir;
  if (fs::is_directory(traj)) {
    dir = traj;
    traj /= "trajectory.csv";
  } else {
    dir = traj.parent_path().empty() ? fs::path(".") : traj.parent_path();
  }
  if (!fs::exists(traj)) throw InputError(traj.string() + ": no such trajectory");
  const fs::path scene_path = a.scene.empty() ? dir / "scene.resolved.toml" : fs::path(a.scene);
  if (!fs::exists(scene_path))
    throw InputError(scene_path.string() + ": not found (pass the run's scene with --scene)");
  refuse_repeated_sets(a.sets);
  const Scene scene = load_scene(scene_path.string(), a.sets);
  const RenderSettings settings = resolve_settings(scene, a, true);
  AnalysisReplay replay(scene);
  if (a.all && !std::isnan(a.time)) throw InputError("--time and --all exclude each other");
  if (a.video && !a.all) throw InputError("--video needs --all");
  if (a.video && find_ffmpeg().empty())
    throw InputError(
        "--video needs the ffmpeg command, which is not installed (apt-get "
        "install ffmpeg); the frames alone can be rendered without --video");
  // A fixed speed scale for a whole sequence: twice the drum's wall speed.
  const double speed_max =
      nice_ceil(2 * std::abs(scene.drum.rpm) * 2 * M_PI / 60 * scene.drum.diameter / 2);

  Renderer renderer(settings.width, settings.height, a.samples);
  const char* cam = camera_name(settings.camera);
  const char* col = color_name(settings.color);
  double draw_s = 0, png_s = 0;
  int frames = 0;
  const auto t_all = Clock::now();

  // The run's own pictures (final.png, frames/) are not render's to replace: --out onto them
  // overwrote them with other sizes and times, exit 0.
  {
    std::error_code ec;
    const fs::path run_dir = fs::weakly_canonical(dir, ec);
    const fs::path target = a.out.empty() ? fs::path() : fs::weakly_canonical(a.out, ec);
    const fs::path frames_dir = run_dir / "frames";
    const bool onto_frames =
        !target.empty() && (target == frames_dir || target.parent_path() == frames_dir);
    const bool onto_final = !target.empty() && target == run_dir / "final.png";
    if (onto_frames || onto_final)
      throw InputError("--out " + a.out + ": that is the run's own " +
                       (onto_final ? std::string("final.png") : std::string("frames/")) +
                       ", which render does not replace; choose another name");
  }

  // A frame the analysis cannot take (other tablets than the first frame's): name the file.
  auto feed = [&](AnalysisReplay& into, const Frame& f) {
    try {
      into.feed(f);
    } catch (const InputError& e) {
      throw InputError(traj.string() + ": " + e.what());
    }
  };

  if (a.all) {
    // Every frame, numbered from 0, into OUT (default RUN_DIR/render_<camera>). On an error the
    // frames written so far go again, and OUT too if this made it.
    const fs::path out = a.out.empty() ? dir / (std::string("render_") + cam) : fs::path(a.out);
    UndoNewDirectory undo(out.string());
    struct RemoveFrames {
      const fs::path& out;
      const int& frames;
      bool keep = false;
      ~RemoveFrames() {
        if (keep) return;
        std::error_code ec;
        char name[32];
        for (int k = 0; k < frames; ++k) {
          std::snprintf(name, sizeof name, "frame_%06d.png", k);
          fs::remove(out / name, ec);
        }
      }
    } written{out, frames};
    const int level = a.png_level >= 0 ? a.png_level : kPngFastLevel;
    double t_first = NAN, t_last = NAN;
    std::signal(SIGINT, on_render_signal);
    std::signal(SIGTERM, on_render_signal);
    // Coating colours on one scale for the whole sequence, the run's final largest surface time
    // rounded up (each frame scaled to its own maximum: 0-0.2 s at t = 0.2, 0-1 s at t = 1, so
    // a video's colours did not compare; 2026-12-17 walkthrough). A first pass finds it.
    RenderSettings sequence = settings;
    if (sequence.color == RenderColor::kCoating) {
      AnalysisReplay first_pass(scene);
      read_trajectory_csv(traj.string(), [&](const Frame& f) {
        if (g_render_stop.load()) throw Interrupted("before the first frame; nothing written");
        feed(first_pass, f);
      });
      double hi = 0;
      for (double v : first_pass.current().coating) hi = std::max(hi, v);
      sequence.coating_max = nice_ceil(hi);
    }
    read_trajectory_csv(traj.string(), [&](const Frame& f) {
      if (g_render_stop.load())
        throw Interrupted("after " + std::to_string(frames) +
                          " frames; those written were removed again");
      feed(replay, f);
      auto t0 = Clock::now();
      const Image img = render_frame(renderer, scene, f, replay.current(), sequence, speed_max);
      draw_s += seconds_since(t0);
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06d.png", frames);
      t0 = Clock::now();
      write_png((out / name).string(), img, level);
      png_s += seconds_since(t0);
      if (frames == 0) t_first = f.t;
      t_last = f.t;
      ++frames;
    });
    if (frames == 0) throw InputError(traj.string() + ": no frames");
    if (!a.quiet)
      std::fprintf(stderr, "drumsim: wrote %d frames (%s camera, %s colours, %dx%d) to %s\n",
                   frames, cam, col, settings.width, settings.height, out.c_str());
    if (a.video) {
      const double fps =
          frames > 1 ? std::clamp((frames - 1) / (t_last - t_first), 1.0, 60.0) : 1.0;
      const std::string mp4 = (out / "video.mp4").string();
      encode_video((out / "frame_%06d.png").string(), fps, mp4, (out / "ffmpeg.log").string());
      if (g_render_stop.load()) {  // (ffmpeg took the Ctrl-C too: its video may be cut short)
        fs::remove(mp4);
        throw Interrupted("while encoding the video; the frames written were removed again");
      }
      if (!a.quiet) std::fprintf(stderr, "drumsim: wrote %s (%.3g frames/s)\n", mp4.c_str(), fps);
    }
    written.keep = true;
    undo.disarm();
  } else {
    // --out is the PNG file: checked before the trajectory is read and drawn (a directory, or
    // a missing parent, failed only at the rename, as a run failure).
    if (!a.out.empty()) {
      const fs::path o(a.out);
      std::error_code ec;
      if (fs::is_directory(o, ec))
        throw InputError("--out " + a.out + ": is a directory; --out names the PNG file (" +
                         "--all writes into a directory)");
      std::string ext = o.extension().string();
      for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (ext != ".png")  // (it overwrote trajectory.csv or scene.resolved.toml with a PNG)
        throw InputError("--out " + a.out + ": --out names the PNG file, ending in .png");
      const fs::path parent = o.parent_path();
      if (!parent.empty() && !fs::is_directory(parent, ec))
        throw InputError("--out " + a.out + ": no directory " + parent.string());
      // Writable? (/proc/x.png failed only after the drawing, as a render failure, exit 1.)
      const std::string probe = a.out + ".tmp";
      if (std::FILE* f = std::fopen(probe.c_str(), "wb")) {
        std::fclose(f);
        std::remove(probe.c_str());
      } else {
        throw InputError("--out " + a.out + ": cannot write there (" + std::strerror(errno) +
                         ")");
      }
    }
    // The frame nearest to --time, or the last one.
    std::optional<Frame> best;
    Coloring best_coloring;
    read_trajectory_csv(traj.string(), [&](const Frame& f) {
      feed(replay, f);
      // Nearest; a tie (also when T is so far off that the differences round alike) goes to
      // the frame on T's side, so a T past the run gives the last frame, not the first.
      const double d = best ? std::abs(f.t - a.time) : 0;
      const double d_best = best ? std::abs(best->t - a.time) : 0;
      if (!best || std::isnan(a.time) || d < d_best ||
          (d == d_best && (f.t - best->t) * (a.time - best->t) > 0)) {
        best = f;
        best_coloring = replay.current();
      }
    });
    if (!best) throw InputError(traj.string() + ": no frames");
    char stem[96];
    std::snprintf(stem, sizeof stem, "render_%s_%s_t%.2f.png", cam, col, best->t);
    const fs::path out = a.out.empty() ? dir / stem : fs::path(a.out);
    auto t0 = Clock::now();
    const Image img = render_frame(renderer, scene, *best, best_coloring, settings, speed_max);
    draw_s += seconds_since(t0);
    t0 = Clock::now();
    write_png(out.string(), img, a.png_level >= 0 ? a.png_level : kPngSmallLevel);
    png_s += seconds_since(t0);
    frames = 1;
    if (!a.quiet)
      std::fprintf(stderr, "drumsim: wrote %s (t = %.3f s, %s camera, %s colours, %dx%d)\n",
                   out.c_str(), best->t, cam, col, settings.width, settings.height);
  }
  if (!a.quiet)
    std::fprintf(stderr,
                 "drumsim: %s; %d frame(s) in %.2f s: %.1f ms drawing + %.1f ms PNG per frame "
                 "(%.1f frames/s rendered, %.1f with PNG)\n",
                 renderer.describe().c_str(), frames, seconds_since(t_all), 1e3 * draw_s / frames,
                 1e3 * png_s / frames, frames / draw_s, frames / (draw_s + png_s));
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* sub = app.add_subcommand("render", "Render PNG snapshots of a saved run (headless)");
  sub->add_option("input", a->input, "Run directory or trajectory.csv")->required();
  auto* time = sub->add_option("--time", a->time, "Render the saved frame nearest to T [s]")
                   ->check(kFiniteNonNegative);
  sub->add_flag("--all", a->all, "Render every saved frame (into --out DIR)")->excludes(time);
  sub->add_option("--camera", a->camera, "end | oblique | nozzle (default: scene [render])");
  sub->add_option("--color", a->color,
                  "uniform | id | alpha | coating | speed (default: scene [render])");
  sub->add_option("--size", a->size, "Image size WxH in pixels (default: scene [render])");
  sub->add_option("--out", a->out,
                  "Output PNG (default RUN_DIR/render_<camera>_<color>_t<T>.png); with --all, a "
                  "directory (default RUN_DIR/render_<camera>)")
      ->check(kNonEmpty);
  sub->add_option("--scene", a->scene, "Scene file (default: the run's scene.resolved.toml)");
  sub->add_option("--set", a->sets,
                  "Override a key of that scene: key.path=value (repeatable), e.g. render.width "
                  "or a fixed spray.center / spray.direction");
  sub->add_flag("--video", a->video, "With --all: also DIR/video.mp4 through ffmpeg");
  sub->add_option("--samples", a->samples, "Multisampling: 1 (off) .. 8")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  sub->add_option("--png-level", a->png_level, "zlib level 0..9 (default 9, with --all 2)")
      ->check(CLI::Range(0, 9));
  sub->add_flag("--quiet,-q", a->quiet, "No informational output");
  return {sub, [a]() { return run_render(*a); }};
}

}  // namespace drumsim
#endif  // DRUMSIM_HAVE_RENDER
