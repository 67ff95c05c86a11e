// `drumsim analyze TRAJECTORY --scene SCENE`: the coating statistics recomputed from a saved
// trajectory — drumsim's trajectory.csv or a LAMMPS/LIGGGHTS `dump custom` file — with the
// same engine and writers as `drumsim run`, so a run analysed offline matches its online numbers.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "analysis/analysis_output.h"
#include "analysis/coating_analysis.h"
#include "cli/commands.h"
#include "cli/job.h"
#include "core/error.h"
#include "core/timestep.h"
#include "io/atomic_file.h"
#include "io/lammps_dump.h"
#include "io/scene_io.h"
#include "io/tablet_csv.h"

namespace drumsim {
namespace {

// A trajectory of another scene (a larger drum): its first frame's tablets must lie in this
// scene's drum, within one radius (the outputs would be meaningless, with exit 0).
void check_fits_the_drum(const Scene& scene, const FrameView& v, const std::string& path) {
  if (!scene.drum.enabled) return;
  const double radius = 0.5 * scene.drum.diameter, half = 0.5 * scene.drum.length;
  int outside = 0, first = -1;
  for (int i = 0; i < v.n; ++i) {
    const double x = v.pos[3 * i], y = v.pos[3 * i + 1], z = v.pos[3 * i + 2];
    const double r = v.radius ? v.radius[i] : 0.0;
    const bool out = std::hypot(x, y) > radius + r ||
                     (scene.drum.end_walls != EndWalls::kNone && std::abs(z) > half + r);
    if (out && outside++ == 0) first = v.id[i];
  }
  if (outside == 0) return;
  char buf[300];
  std::snprintf(buf, sizeof buf,
                ": %d of %d tablets (the first: id %d) lie outside the scene's drum (diameter "
                "%g m, length %g m) at t = %g s: this trajectory is not of that scene",
                outside, v.n, first, scene.drum.diameter, scene.drum.length, v.t);
  throw InputError(path + buf);
}

}  // namespace

Command add_analyze_command(CLI::App& app) {
  struct Args {
    std::string trajectory, scene, out, format = "auto";
    std::vector<std::string> sets;
    bool frame_alpha = false, quiet = false;
    double dt = 0;
    long long step0 = 0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "analyze", "Recompute the coating statistics from a trajectory (CSV or LAMMPS dump)");
  sub->add_option("trajectory", a->trajectory,
                  "trajectory.csv of a run, or a LAMMPS/LIGGGHTS 'dump custom' text file")
      ->required();
  sub->add_option("--scene", a->scene, "Scene file: drum, spray zone and analysis settings")
      ->required();
  sub->add_option("--out", a->out, "Output directory (default: <trajectory dir>/analysis)")->check(kNonEmpty);
  sub->add_flag("--frame-alpha", a->frame_alpha, "Also write frame_alpha.csv (t,id,alpha)");
  sub->add_option("--set", a->sets, "Override a scene key: key.path=value (repeatable)");
  sub->add_option("--format", a->format, "auto | csv | lammps")
      ->check(CLI::IsMember({"auto", "csv", "lammps"}))
      ->capture_default_str();
  CLI::Option* dt_opt = sub->add_option("--dt", a->dt,
                  "LAMMPS dumps: seconds per TIMESTEP (default: the scene's simulation.dt, "
                  "\"auto\" resolved as for a run)")
      ->check(kFinitePositive);
  CLI::Option* step0_opt =
      sub->add_option("--step0", a->step0, "LAMMPS dumps: TIMESTEP at which rotation started")
          ->capture_default_str();
  sub->add_flag("--quiet,-q", a->quiet, "No informational output");

  return {
      sub, [a, dt_opt, step0_opt]() {
        namespace fs = std::filesystem;
        refuse_repeated_sets(a->sets);
        Scene scene = load_scene(a->scene, a->sets);
        // A run's scene.resolved.toml: the run's scene name, not "scene.resolved".
        if (const std::string name = resolved_scene_name(a->scene); !name.empty())
          scene.name = name;
        const bool lammps =
            a->format == "lammps" || (a->format == "auto" && looks_like_lammps_dump(a->trajectory));
        // (they were ignored: a drumsim CSV carries its times)
        if (!lammps && (dt_opt->count() > 0 || step0_opt->count() > 0))
          throw InputError("analyze: --dt and --step0 are for LAMMPS dumps; " + a->trajectory +
                           " is a drumsim trajectory CSV, which has its times");
        const fs::path parent = fs::path(a->trajectory).parent_path();
        std::string out = a->out;
        if (out.empty()) out = (parent.empty() ? fs::path("analysis") : parent / "analysis").string();
        // A run's directory, this trajectory's or another's: its summary.json and tablets.csv
        // would be replaced by this re-analysis (and its state hash and timings lost).
        std::error_code ec;
        if (fs::exists(fs::path(out) / "scene.resolved.toml", ec)) {
          const bool own = fs::equivalent(out, parent.empty() ? fs::path(".") : parent, ec);
          throw InputError("analyze --out " + out + ": that is " +
                           (own ? "the run's own directory" : "another run's directory") +
                           ", whose summary.json this would overwrite; leave --out out (" +
                           (parent / "analysis").string() + ") or choose another");
        }
        UndoNewDirectory undo(out);  // an error below leaves no empty directory

        CoatingAnalysis engine(scene);
        std::optional<AtomicFile> alpha_file;
        if (a->frame_alpha) {
          alpha_file.emplace(out + "/frame_alpha.csv");
          alpha_file->write("t,id,alpha\n");
        }
        // Frames in the window [.., duration]: one beyond it by more than half a frame
        // spacing is a later part of the run and is left out.
        const double duration = scene.simulation.duration;
        double dt = a->dt, prev_t = NAN, widest = 0;  // widest: the largest frame spacing
        int read = 0, used = 0, after = 0, analysed = 0;
        auto on_frame = [&](const Frame& f) {
          ++read;
          FrameView v = f.view();
          if (lammps) {
            if (dt <= 0) dt = scene.simulation.dt;
            if (dt <= 0) {
              dt = resolve_time_step(scene, f.radius, 0.0).dt;
              // (a dump of other tablets was timed by their dt without a word, its frames then
              // dropped as "after the duration")
              const double r_dump = f.radius.empty()
                                        ? 0.0
                                        : *std::min_element(f.radius.begin(), f.radius.end());
              const double r_scene = 0.5 * scene.tablets.diameter;
              if (!a->quiet && scene.tablets.initial.empty() &&
                  !(scene.tablets.diameter_std > 0) && std::abs(r_dump - r_scene) > 1e-9 * r_scene)
                std::fprintf(stderr,
                             "drumsim: note: the dump's smallest tablet (r = %.4g m) is not the "
                             "scene's (tablets.diameter = %.4g m): TIMESTEP is read as the "
                             "automatic dt of the dump's tablets, %.4g s; pass --dt if that "
                             "is not the run's\n",
                             r_dump, scene.tablets.diameter, dt);
            }
            v.t = (f.t - static_cast<double>(a->step0)) * dt;
          }
          const double spacing = std::isnan(prev_t) ? 0.0 : v.t - prev_t;
          if (v.t > duration + 0.5 * spacing + 1e-12 * duration) {
            ++after;
            return;
          }
          widest = std::max(widest, spacing);
          if (used == 0) check_fits_the_drum(scene, v, a->trajectory);
          if (v.t >= scene.analysis.start) ++analysed;
          try {
            engine.add_frame(v);
          } catch (const InputError& e) {
            throw InputError(a->trajectory + ": " + e.what());
          }
          prev_t = v.t;
          ++used;
          if (alpha_file) {
            const double t = canonical_time(v.t);
            for (int i = 0; i < v.n; ++i)
              alpha_file->printf("%.12g,%d,%.9g\n", t, v.id[i], engine.alpha()[i]);
          }
        };
        if (lammps)
          read_lammps_dump(a->trajectory, on_frame);
        else
          read_trajectory_csv(a->trajectory, on_frame);
        if (used == 0)
          throw InputError(a->trajectory + ": no frames within the analysis window (t <= " +
                           std::to_string(duration) + " s)");
        // (a window with no time in it gave exit 0 and empty statistics)
        if (analysed < 2) {
          char buf[300];
          std::snprintf(buf, sizeof buf,
                        ": %d frame(s) from analysis.start = %g s to simulation.duration = %g s "
                        "(the frames used reach t = %g s%s); the statistics need two",
                        analysed, scene.analysis.start, duration, prev_t,
                        lammps ? "; check --dt and --step0" : "");
          throw InputError(a->trajectory + buf);
        }

        nlohmann::json summary;
        summary["scene"] = scene.name;
        summary["trajectory"] = a->trajectory;
        summary["format"] = lammps ? "lammps-dump" : "drumsim-csv";
        if (lammps) summary["dump_dt_s"] = dt, summary["dump_step0"] = a->step0;
        summary["frames_read"] = read;
        summary["frames_used"] = used;
        summary["frames_after_duration"] = after;
        summary["n_tablets"] = static_cast<int>(engine.ids().size());
        write_analysis_outputs(engine, out, summary);
        if (alpha_file) alpha_file->commit();
        write_file_atomic(out + "/summary.json", summary.dump(2) + "\n");
        undo.disarm();
        warn_if_nothing_sprayed(summary);  // (run warned, analyze of the same run did not)
        // A trajectory that ends before the run did (cut short, or a dump of part of it): the
        // statistics cover less than the scene says, which only analysis_window_s showed.
        if (prev_t < duration - std::max(1.5 * widest, 1e-9 * duration))
          std::fprintf(stderr,
                       "drumsim: warning: the frames end at t = %.4g s, before simulation.duration "
                       "= %.4g s: the statistics cover [%.4g, %.4g] s only\n",
                       prev_t, duration, scene.analysis.start, prev_t);
        if (!a->quiet) {
          print_results(summary);
          // The widest spacing, not the mean: a run's last frame comes early when the interval
          // does not divide the run, and pulled the mean below the threshold (2026-12-17 review).
          const double interval = widest;
          // Coarse frames miss short passes and merge others: T_s and sigma hardly move, the
          // literal T_c grows (default scene, 2026-12-17: +16 % at 10 ms, +106 % at 50 ms).
          if (interval > 1.5 * scene.output.sample_interval)
            std::fprintf(stderr,
                         "drumsim: warning: frames are %.3g s apart, coarser than "
                         "output.sample_interval = %.3g s: short passes are missed, so the "
                         "circulation time comes out too long (about +16 %% at 10 ms, +100 %% at "
                         "50 ms on the default scene; T_s and its sigma within ~2 %%). For T_c, "
                         "analyse during the run or write the trajectory every <= 4 ms "
                         "(docs/analysis.md)\n",
                         interval, scene.output.sample_interval);
          std::fprintf(stderr,
                       "drumsim: analysed %d frames of %d tablets (%d from analysis.start = %g s, "
                       "%d read); wrote %s/summary.json\n",
                       used, static_cast<int>(engine.ids().size()), analysed,
                       scene.analysis.start, read, out.c_str());
        }
        return 0;
      }};
}

}  // namespace drumsim
