// drumsim compare SCENE --backends dem,bullet [--seeds K] [--out DIR] [--set k=v]...
// Per seed (scene seed + k): one prepare(), so every backend starts from the identical settled
// packing; each backend then runs through run_job into DIR/<backend>/seed<seed>/. Afterwards the
// bounce checks run per backend and compare.md / compare.csv / compare.json are written.
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <system_error>

#include "backends/backend.h"
#include "cli/commands.h"
#include "cli/compare.h"
#include "cli/job.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/scene_io.h"

namespace drumsim {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_compare_signal(int) { g_stop.store(true); }

std::vector<std::string> parse_backends(const std::string& list) {
  if (list.find_first_not_of(" \t") == std::string::npos)
    throw InputError("--backends: give at least one backend, e.g. dem,bullet");
  const std::vector<std::string> known = backend_names();
  std::vector<std::string> out;
  // Every field between commas, a trailing empty one too ("dem," ran dem).
  for (std::size_t from = 0;;) {
    const std::size_t comma = list.find(',', from);
    std::string name = list.substr(from, comma == std::string::npos ? comma : comma - from);
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    if (name.empty()) throw InputError("--backends " + list + ": an empty name");
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string all;
      for (const std::string& k : known) all += (all.empty() ? "" : ", ") + k;
      throw InputError("--backends: unknown backend '" + name + "' (available: " + all + ")");
    }
    if (std::find(out.begin(), out.end(), name) != out.end())
      throw InputError("--backends " + list + ": '" + name + "' given twice");
    out.push_back(name);
    if (comma == std::string::npos) return out;
    from = comma + 1;
  }
}

// CPU seconds of this process and of its finished children (user + system): a LIGGGHTS run is
// a child process (mpirun and its ranks, when --procs > 1), which std::clock() left out (its
// CPU per simulated second came out 0.91 s/s against ~5 in its own log).
double cpu_seconds_with_children() {
  double total = 0;
  for (const int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    if (getrusage(who, &u) != 0) continue;
    total += static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
             1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  return total;
}

// Diagnostics compare adds to a finished run (stored under "compare" in its record).
nlohmann::json run_diagnostics(const Scene& scene, const std::string& dir,
                               const nlohmann::json& summary, double cpu_s) {
  nlohmann::json d;
  d["cpu_s"] = cpu_s;
  const double sim = summary.value("simulated_s", 0.0), wall = summary.value("wall_s", 0.0);
  const int n = summary.value("n_tablets", 0);
  // Bullet takes its own steps (the summary counts them); the others step with dt_s.
  const double step = summary.value("backend_dt_s", summary.value("dt_s", 0.0));
  const double steps =
      summary.value("backend_steps", step > 0 ? std::ceil(sim / step * (1 - 1e-9)) : 0.0);
  d["step_s"] = step;
  if (sim > 0 && wall > 0 && step > 0) {
    d["wall_s_per_simulated_s"] = wall / sim;
    d["particle_steps_per_s"] = n * steps / wall;
  }
  if (sim > 0 && cpu_s > 0) {
    d["cpu_s_per_simulated_s"] = cpu_s / sim;
    d["particle_steps_per_cpu_s"] = n * steps / cpu_s;
  }
  const std::string traj = dir + "/trajectory.csv";
  if (std::filesystem::exists(traj)) {
    const compare::BedAngles a = compare::bed_angles(traj, scene, 0.5 * sim);
    if (a.frames > 0 && std::isfinite(a.centroid_mean)) d["bed_centroid_angle_deg"] = a.centroid_mean;
    if (a.frames > 0 && std::isfinite(a.surface_mean)) d["bed_surface_angle_deg"] = a.surface_mean;
    d["bed_angle_frames"] = a.frames;
  }
  return d;
}

// --out: a new directory, or an earlier compare's (its report and runs are replaced). Into an
// earlier compare of other backends or seeds the stale runs stayed beside the new report; into
// a user's directory or a run's, compare.md and dem/ were written among its files.
void check_compare_out(const std::string& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) throw InputError("--out " + out + ": not a directory");
  if (fs::exists(out + "/compare.json", ec)) return;
  refuse_other_output(out, "compare");
  if (!fs::is_empty(out, ec))
    throw InputError("--out " + out + ": not empty and not an earlier compare's directory; "
                     "choose another");
}
// A run's directory in the compare's: named by the seed itself (seed 1 in dem/seed1), as a
// sweep names its runs (<backend>-seed<seed>).
std::string seed_dir(const std::string& backend, std::uint64_t seed) {
  return backend + "/seed" + std::to_string(seed);
}

// The earlier compare's report and the run directories it lists (once this one is accepted).
void remove_earlier_compare(const std::string& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::ifstream in(out + "/compare.json");
  if (!in) return;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_object() && j.contains("runs") && j["runs"].is_array())
    for (const auto& run : j["runs"]) {
      if (!run.is_object() || !run.contains("dir") || !run["dir"].is_string()) continue;
      // <backend>/seed<seed>, as compare writes it: nothing absolute or with "..", never outside.
      const fs::path rel(run["dir"].get<std::string>());
      if (rel.is_absolute() || rel.empty() ||
          std::any_of(rel.begin(), rel.end(), [](const fs::path& p) { return p == ".."; }))
        continue;
      const fs::path d = fs::path(out) / rel;
      fs::remove_all(d, ec);
      fs::remove(d.parent_path(), ec);  // the backend's directory, if now empty
    }
  for (const char* f : {"compare.md", "compare.csv", "compare.json"}) fs::remove(out + "/" + f, ec);
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  struct Args {
    std::string scene, backends = "dem,bullet", out;
    int seeds = 1, threads = 1;
    std::vector<std::string> sets;
    bool quiet = false, frames = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "compare", "Run one scene through several backends from the same settled packings");
  sub->add_option("scene", a->scene, "Scene file (TOML)")->required();
  sub->add_option("--backends", a->backends,
                  "Comma-separated backends; the first is the reference of relative differences")
      ->capture_default_str();
  sub->add_option("--seeds", a->seeds, "Number of fills: seeds scene seed + 0 .. K-1")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_option("--out", a->out, "Output directory (default runs/compare-<scene-name>)")->check(kNonEmpty);
  sub->add_option("--threads", a->threads, "Threads for the DEM kernel")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sub->add_option("--set", a->sets, "Override a scene key: key.path=value (repeatable)");
  sub->add_flag("--frames", a->frames, "Also render PNG frames in every run (slower)");
  sub->add_flag("--quiet,-q", a->quiet, "No progress or informational output");
  return {sub, [a]() {
            const std::vector<std::string> backends = parse_backends(a->backends);
            refuse_repeated_sets(a->sets);
            const Scene base = load_scene(a->scene, a->sets);
            // Seeds seed .. seed + K - 1 must stay scene seeds (TOML integers, at most 2^63 - 1).
            if (base.simulation.seed >
                static_cast<std::uint64_t>(INT64_MAX) - static_cast<std::uint64_t>(a->seeds - 1))
              throw InputError("--seeds " + std::to_string(a->seeds) + ": simulation.seed = " +
                               std::to_string(base.simulation.seed) +
                               " + " + std::to_string(a->seeds - 1) +
                               " passes the largest seed, 9223372036854775807");
            const std::string out = a->out.empty() ? "runs/compare-" + base.name : a->out;
            check_compare_out(out);
            UndoNewDirectory undo(out);  // until the runs begin
            std::signal(SIGINT, on_compare_signal);
            std::signal(SIGTERM, on_compare_signal);
            // (both were silent: frames asked for in the scene and not drawn, or --frames with
            // nothing to draw)
            if (!a->frames && base.output.frame_interval > 0)
              std::fprintf(stderr, "drumsim: note: output.frame_interval is set, but compare "
                                   "runs draw no frames without --frames\n");
            if (a->frames && !(base.output.frame_interval > 0))
              std::fprintf(stderr, "drumsim: note: --frames draws only the final snapshot: "
                                   "output.frame_interval is 0 (set it to draw frames)\n");
            if (!base.tablets.initial.empty() && a->seeds > 1 && !a->quiet)
              std::fprintf(stderr, "drumsim: tablets.initial is set: every seed starts from the "
                                   "same packing\n");

            compare::ReportInput in;
            in.command = "drumsim compare " + a->scene + " --backends " + a->backends +
                         " --seeds " + std::to_string(a->seeds) + " --out " + out;
            for (const std::string& s : a->sets) in.command += " --set " + s;
            in.scene_path = a->scene;
            in.scene = &base;
            in.backends = backends;
            bool failed = false;
            const int threads = usable_threads(a->threads);

            // Runs: one shared packing per seed, every backend from it.
            for (int k = 0; k < a->seeds && !g_stop.load(); ++k) {
              Scene scene = base;
              scene.simulation.seed = base.simulation.seed + k;
              if (!a->quiet)
                std::fprintf(stderr, "drumsim: seed %llu (%d of %d)\n",
                             static_cast<unsigned long long>(scene.simulation.seed), k + 1,
                             a->seeds);
              Prepared p;
              try {
                // Every backend's settings before each seed's settling and runs (a Bullet step
                // it refuses used to fail after the DEM runs, exit 1): exit 2. (They can differ
                // by seed: a size spread draws other radii, and r_min sets Bullet's limit.)
                p = prepare_with_progress(scene, true, a->quiet, &g_stop, [&](const Model& m) {
                  for (const std::string& b : backends) check_backend_settings(scene, m, b);
                });
              } catch (const Interrupted&) {
                break;  // while settling: the report covers the runs that finished
              }
              if (k == 0) {
                remove_earlier_compare(out);
                // A placeholder report listing the runs to come, so that a compare that dies
                // part-way leaves a directory the same command can take over again.
                nlohmann::json stub = {{"incomplete", true}, {"runs", nlohmann::json::array()}};
                for (const std::string& b : backends)
                  for (int s = 0; s < a->seeds; ++s)
                    stub["runs"].push_back({{"dir", seed_dir(b, base.simulation.seed + s)}});
                write_file_atomic(out + "/compare.json", stub.dump(2) + "\n");
                undo.disarm();
              }
              for (const std::string& b : backends) {
                if (g_stop.load()) break;
                compare::RunRecord rec;
                rec.backend = b;
                rec.seed_index = k;
                rec.seed = scene.simulation.seed;
                rec.dir = seed_dir(b, scene.simulation.seed);
                JobOptions o;
                o.backend = b;
                o.out_dir = out + "/" + rec.dir;
                o.threads = threads;
                o.quiet = a->quiet;
                o.frames = a->frames;
                o.stop = &g_stop;
                try {
                  const double c0 = cpu_seconds_with_children();
                  rec.summary = run_job(scene, p, o);
                  const double cpu = cpu_seconds_with_children() - c0;
                  rec.summary["compare"] =
                      run_diagnostics(scene, o.out_dir, rec.summary, cpu);
                  if (rec.summary.value("interrupted", false)) in.interrupted = true;
                } catch (const std::exception& e) {
                  rec.error = e.what();
                  failed = true;
                  std::fprintf(stderr, "\ndrumsim: %s seed %llu failed: %s\n", b.c_str(),
                               static_cast<unsigned long long>(scene.simulation.seed), e.what());
                }
                std::error_code ec;  // a run whose setup was refused leaves no directory
                rec.dir_kept = std::filesystem::exists(o.out_dir, ec);
                in.runs.push_back(std::move(rec));
              }
            }
            if (g_stop.load()) in.interrupted = true;

            // Bounce checks per backend (seconds each); Ctrl-C leaves the report without them.
            try {
              for (const std::string& b : backends)
                if (!in.interrupted)
                  in.checks.emplace_back(b, compare::run_bounce_checks(base, b, &g_stop));
            } catch (const Interrupted&) {
              in.interrupted = true;
              in.checks.clear();
            }

            // Interrupted while settling the first seed: nothing ran, nothing is written (as for
            // run; it wrote a report of 0 seeds with empty bounce checks).
            if (in.runs.empty() && in.interrupted) {
              std::fprintf(stderr, "\ndrumsim: interrupted while settling; nothing was written\n");
              return static_cast<int>(kExitInterrupted);
            }
            undo.disarm();
            compare::write_report(out, compare::build_report(in));
            if (!a->quiet)
              std::fprintf(stderr, "drumsim: wrote %s/compare.md, compare.csv, compare.json\n",
                           out.c_str());
            if (in.interrupted) return static_cast<int>(kExitInterrupted);
            return failed ? static_cast<int>(kExitRuntime) : 0;
          }};
}

}  // namespace drumsim
