#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "cli/job.h"
#include "core/error.h"
#include "io/scene_io.h"
#ifdef DRUMSIM_HAVE_RENDER
#include "cli/frame_observer.h"
#endif

namespace drumsim {
namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

}  // namespace

Command add_run_command(CLI::App& app) {
  struct Args {
    std::string scene, backend = "dem", out, resume;
    int threads = 1, procs = 1;
    std::vector<std::string> sets;
    bool quiet = false, video = false, export_only = false, keep_dumps = false;
    std::string liggghts_walls = "primitive";
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand("run", "Run a scene: settle, rotate, analyse, write outputs");
  auto* scene_opt = sub->add_option("scene", a->scene, "Scene file (TOML)");
  sub->add_option("--resume", a->resume,
                  "Continue the interrupted run in this directory from its checkpoint")
      ->excludes(scene_opt);
  CLI::Option* backend_opt =
      sub->add_option("--backend", a->backend, "Solver backend: dem | bullet | liggghts")
          ->capture_default_str();
  CLI::Option* out_opt =
      sub->add_option("--out", a->out, "Output directory (default runs/<scene-name>)")
          ->check(kNonEmpty);
  sub->add_option("--threads", a->threads, "Threads for the DEM kernel")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sub->add_option("--procs", a->procs, "MPI processes for --backend liggghts")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  sub->add_flag("--export-only", a->export_only,
                "--backend liggghts: write the deck into <out>/liggghts and stop (run it elsewhere)");
  sub->add_flag("--keep-dumps", a->keep_dumps,
                "--backend liggghts: keep every dump frame (default: only the last)");
  CLI::Option* walls_opt = sub->add_option("--liggghts-walls", a->liggghts_walls,
                  "--backend liggghts: primitive (analytic cylinder) | mesh (rotating STL)")
      ->check(CLI::IsMember({"primitive", "mesh"}))
      ->capture_default_str();
  sub->add_option("--set", a->sets, "Override a scene key: key.path=value (repeatable)");
  sub->add_flag("--quiet,-q", a->quiet, "No progress or informational output");
#ifdef DRUMSIM_HAVE_RENDER
  sub->add_flag("--video", a->video,
                "Also DIR/frames.mp4 from the PNG frames (needs ffmpeg, output.frame_interval > 0)");
#endif
  return {sub, [a, backend_opt, out_opt, walls_opt]() {
            if (a->scene.empty() && a->resume.empty())
              throw InputError("run: give a SCENE file or --resume DIR");
            if (!a->resume.empty() && !a->sets.empty())
              throw InputError("run --resume: --set cannot change a run that is being resumed");
            // (they were ignored: the checkpoint names its backend, the run its directory)
            if (!a->resume.empty() && (backend_opt->count() > 0 || out_opt->count() > 0))
              throw InputError("run --resume: the backend and the directory are the resumed "
                               "run's; remove --backend and --out");
            // (the other LIGGGHTS options are checked with the job's; this one has a default)
            if (walls_opt->count() > 0 && a->backend != "liggghts")
              throw InputError("--liggghts-walls is for --backend liggghts");
            JobOptions o;
            o.threads = usable_threads(a->threads);
            o.quiet = a->quiet;
            o.video = a->video;
            o.procs = a->procs;
            o.export_only = a->export_only;
            o.keep_dumps = a->keep_dumps;
            o.liggghts_walls = a->liggghts_walls;
            o.stop = &g_stop;
            Scene scene;
            Prepared p;
            std::vector<std::uint8_t> payload;
            if (!a->resume.empty()) {
              payload = load_resume(a->resume, scene, p, o.backend);
              o.out_dir = a->resume;
            } else {
              refuse_repeated_sets(a->sets);
              scene = load_scene(a->scene, a->sets);
              o.backend = a->backend;
              o.out_dir = a->out.empty() ? "runs/" + scene.name : a->out;
              // (into a sweep's directory it mixed its files with the sweep's, which then
              // refused to continue there)
              refuse_other_output(o.out_dir, "run");
            }
#ifdef DRUMSIM_HAVE_RENDER
            if (a->video) check_video_request(scene);
#endif
            check_job_options(o);
            std::signal(SIGINT, on_signal);
            std::signal(SIGTERM, on_signal);
            if (a->resume.empty()) {
              // An --out that cannot be made or written is refused before the settling too
              // (what this makes is removed again; run_job makes it for the run).
              { const UndoNewDirectory probe(o.out_dir); }
              p = prepare_with_progress(scene, true, a->quiet, &g_stop, [&](const Model& m) {
                check_backend_settings(scene, m, o.backend, !o.export_only);
              });
            }
            const nlohmann::json s = run_job(scene, p, o, a->resume.empty() ? nullptr : &payload);
            if (o.export_only) {
              if (!a->quiet)
                std::fprintf(stderr,
                             "drumsim: wrote the LIGGGHTS deck to %s (run it there with ./run.sh "
                             "<processes>; docs/liggghts.md)\n",
                             (o.out_dir + "/" + s["liggghts_dir"].get<std::string>()).c_str());
              return 0;
            }
            if (s.value("interrupted", false)) {
              std::fprintf(stderr, "\ndrumsim: interrupted at t = %.4f s; %s\n",
                           s["time_s"].get<double>(),
                           s["checkpoint"].get<bool>()
                               ? ("checkpoint written; continue with: drumsim run --resume " +
                                  o.out_dir).c_str()
                               : "this backend cannot checkpoint, so the run cannot be "
                                 "continued (its scene.resolved.toml and initial.csv stay)");
              return 130;
            }
            if (s.contains("alpha_trace_missing_ids"))  // a warning even with --quiet
              std::fprintf(stderr,
                           "drumsim: warning: analysis.alpha_trace_ids %s name no tablet of this "
                           "run; alpha_trace.csv has none of them\n",
                           s["alpha_trace_missing_ids"].dump().c_str());
            warn_if_nothing_sprayed(s);
            if (!a->quiet) print_results(s);
            if (!a->quiet)
              std::fprintf(stderr, "drumsim: wrote %s/summary.json (%.3g M particle-steps/s)\n",
                           o.out_dir.c_str(), s["particle_steps_per_s"].get<double>() * 1e-6);
            return 0;
          }};
}

Command add_schema_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("schema", "Print the scene-file reference (Markdown)");
  return {sub, []() {
            std::fputs(scene_schema_markdown().c_str(), stdout);
            return 0;
          }};
}

}  // namespace drumsim
