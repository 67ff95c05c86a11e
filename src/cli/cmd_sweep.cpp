// `drumsim sweep STUDY`: the paper's whole study in one command (issue 7). Runs every case of a
// study file with a worker pool, resumable, and writes results.csv, study.json and the plots.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "backends/backend.h"
#include "cli/commands.h"
#include "cli/job.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/input_file.h"
#include "sim/runner.h"
#include "sweep/plots.h"
#include "sweep/results.h"
#include "sweep/study.h"
#include "sweep/sweep_runner.h"

namespace drumsim {
namespace {

std::atomic<bool> g_sweep_stop{false};

// First SIGINT/SIGTERM: stop cleanly (running jobs checkpoint). Second: leave at once.
extern "C" void on_sweep_signal(int) {
  if (g_sweep_stop.exchange(true)) _exit(kExitInterrupted);
}

// --list: one line per run, in the order the sweep starts them (scheduled_before).
void list_runs(const Study& study, std::vector<int> selected, const std::string& out) {
  std::stable_sort(selected.begin(), selected.end(),
                   [&](int a, int b) { return scheduled_before(study.runs[a], study.runs[b]); });
  double total = 0;
  int stale = 0;
  std::printf("%-36s %-9s %5s %8s %9s %10s  %s\n", "case", "backend", "seed", "tablets",
              "steps", "work [Gps]", "state");
  for (int k : selected) {
    const StudyRun& r = study.runs[k];
    const std::string dir = out + "/" + r.dir;
    const char* state = run_dir_state(r, dir);
    stale += std::string_view(state) == "done, but not this run";
    std::printf("%-36s %-9s %5llu %8d %9.0f %10.3f  %s\n", study.points[r.point].id.c_str(),
                r.backend.c_str(), static_cast<unsigned long long>(r.seed),
                r.scene.tablets.count, r.cost / r.scene.tablets.count, r.cost * 1e-9, state);
    total += r.cost;
  }
  std::printf("%zu runs, %.2f G particle-steps of rotation in all\n", selected.size(),
              total * 1e-9);
  if (stale)  // (they showed as done, and the sweep then refused them)
    std::printf("%d run director%s in %s hold%s another scene or backend than the study now asks "
                "for: the sweep refuses them; use a new --out or delete them\n",
                stale, stale == 1 ? "y" : "ies", out.c_str(), stale == 1 ? "s" : "");
  const bool bullet = std::any_of(selected.begin(), selected.end(),
                                  [&](int k) { return study.runs[k].backend == "bullet"; });
  if (bullet)  // (its rows showed the DEM's steps as if they were Bullet's own)
    std::printf("steps and work are at the DEM kernel's dt for every backend (the scheduling "
                "estimate); Bullet steps at its own backend.bullet.dt\n");
}

// The 1, 5 and 15 minute load averages (empty when unknown).
std::vector<double> load_average() {
  double l[3];
  if (getloadavg(l, 3) != 3) return {};
  return {l[0], l[1], l[2]};
}

// timing.json: what this sweep cost and on what machine, for the record.
nlohmann::json timing_record(const SweepReport& r, int jobs, const std::vector<double>& load0) {
  rusage self{};
  getrusage(RUSAGE_SELF, &self);
  auto secs = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  std::string cpu_model;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu_model = line.substr(line.find(':') + 2);
      break;
    }
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  nlohmann::json j;
  j["wall_s"] = r.wall_s;
  j["cpu_s"] = secs(self.ru_utime) + secs(self.ru_stime);
  j["jobs"] = jobs;
  j["runs_now"] = r.ran;
  j["runs_reused"] = r.reused;
  j["runs_failed"] = r.failed;
  j["interrupted"] = r.stopped;
  j["cores_online"] = sysconf(_SC_NPROCESSORS_ONLN);
  j["cpu_model"] = cpu_model;
  j["host"] = host;
  j["load_average_start"] = load0;
  j["load_average_end"] = load_average();
  return j;
}

// One sweep per output directory at a time: an exclusive flock on DIR/sweep.lock, released
// when the process ends however it ends.
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& dir) {
    const std::string path = dir + "/sweep.lock";
    fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(path + ": cannot create the lock file");
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      close(fd_);
      throw InputError(dir + ": another drumsim sweep is running in this directory");
    }
  }
  ~DirectoryLock() { close(fd_); }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

int plots(const std::string& dir, bool quiet, bool required) {
  const PlotResult p = make_plots(dir, quiet);
  if (p.status == PlotStatus::kOk) {
    if (!quiet) std::fprintf(stderr, "drumsim sweep: plots in %s/plots\n", dir.c_str());
    return kExitOk;
  }
  std::fprintf(stderr, "drumsim sweep: %s: %s\n",
               required ? "error" : "warning: plots skipped", p.message.c_str());
  if (p.status == PlotStatus::kBadInput && required) return kExitBadInput;  // --plots-only
  if (p.status == PlotStatus::kFailed || required) return kExitRuntime;
  return kExitOk;
}

}  // namespace

// What plot_study.py reads, checked first so that a damaged sweep directory is an input error
// naming the file, not a Python traceback: study.json an object whose "series" are objects with
// a "name", results.csv starting with its header.
static void check_sweep_files(const std::string& dir) {
  const std::string json_path = dir + "/study.json";
  std::ifstream in = open_input(json_path, "sweep's study.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw InputError(json_path + ": not a JSON object (not written by drumsim sweep?)");
  const auto series = j.find("series");
  if (series == j.end() || !series->is_array())
    throw InputError(json_path + ": no \"series\" array");
  for (const auto& s : *series)
    if (!s.is_object() || !s.contains("name") || !s["name"].is_string())
      throw InputError(json_path + ": a series without a \"name\"");
  const std::string csv_path = dir + "/results.csv";
  std::ifstream csv = open_input(csv_path, "sweep's results.csv");
  std::string header;
  std::getline(csv, header);
  if (header.rfind("case,series,backend,seed,status,dir,error", 0) != 0)
    throw InputError(csv_path + ": line 1: not the results header (case,series,backend,...)");
  if (csv.eof())  // the file ends in its header line: cut off (no rows, plots drawn of nothing)
    throw InputError(csv_path + ": line 1: the file ends in its header line (cut off?); "
                     "drumsim sweep writes the header, a newline and a row per run");
  // A directory where the script writes a file (a Python traceback).
  std::error_code ec;
  if (std::filesystem::is_directory(dir + "/trends.md", ec))
    throw InputError(dir + "/trends.md: is a directory; the plots write trends.md there");
}

// --out must be this study's directory or a new one: into another study's sweep it rewrote
// study.json and results.csv (the other's runs left unlisted beside them), exit 0; a run's or
// a compare's directory took the sweep's files too.
static void check_sweep_out(const std::string& out, const Study& study) {
  refuse_other_output(out, "sweep");
  std::error_code ec;
  if (!std::filesystem::exists(out + "/study.json", ec)) return;
  std::ifstream in = open_input(out + "/study.json", "sweep's study.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  const std::string name = j.is_object() && j.contains("name") && j["name"].is_string()
                               ? j["name"].get<std::string>()
                               : std::string();
  if (name != study.name)
    throw InputError("--out " + out + ": holds the sweep of " +
                     (name.empty() ? std::string("something else") : "study '" + name + "'") +
                     ", not of '" + study.name + "'; choose another directory");
}

Command add_sweep_command(CLI::App& app) {
  struct Args {
    std::string study, out, plots_only;
    int jobs = 1;
    std::vector<std::string> sets, backends;
    bool quiet = false, no_plots = false, list = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "sweep", "Run a study (a grid of cases over a base scene): results.csv and plots");
  auto* study_opt = sub->add_option("study", a->study, "Study file (TOML, docs/study-format.md)");
  auto* plots_opt = sub->add_option("--plots-only", a->plots_only,
                                    "Only redraw the plots of an existing sweep directory")
                        ->excludes(study_opt);
  sub->add_option("--jobs,-j", a->jobs, "Runs at a time (each single-threaded)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sub->add_option("--out", a->out, "Output directory (default runs/studies/<study-name>)")->check(kNonEmpty);
  sub->add_option("--set", a->sets,
                  "Override for every case: a scene key (key.path=value) or study.seeds / "
                  "study.backends (repeatable)");
  sub->add_option("--backend", a->backends, "Run only this backend (repeatable)");
  sub->add_flag("--no-plots", a->no_plots, "Do not draw the plots");
  sub->add_flag("--list", a->list, "List the runs (tablets, steps, estimated work) and exit")
      ->excludes(plots_opt);  // (--plots-only ignored it)
  sub->add_flag("--quiet,-q", a->quiet, "No progress or informational output");
  return {sub, [a]() {
            if (!a->plots_only.empty()) {
              for (const char* f : {"/study.json", "/results.csv"})
                if (!std::filesystem::exists(a->plots_only + f))
                  throw InputError(a->plots_only + f + ": not found (not a sweep directory?)");
              check_sweep_files(a->plots_only);
              return plots(a->plots_only, a->quiet, true);
            }
            if (a->study.empty()) throw InputError("sweep: give a STUDY file or --plots-only DIR");
            refuse_repeated_sets(a->sets);
            Study study = load_study(a->study, a->sets, a->backends);

            // Backends this machine cannot run are skipped (an explicitly asked one is an error).
            std::vector<std::pair<std::string, std::string>> skipped;
            for (const std::string& b : study.backends) {
              const std::string why = backend_unavailable(b);
              if (why.empty()) continue;
              if (!a->backends.empty()) throw InputError("--backend " + b + ": " + why);
              skipped.emplace_back(b, why);
              std::fprintf(stderr, "drumsim sweep: warning: skipping backend '%s': %s\n",
                           b.c_str(), why.c_str());
            }
            std::vector<int> selected;
            for (int k = 0; k < static_cast<int>(study.runs.size()); ++k) {
              const std::string& b = study.runs[k].backend;
              if (std::none_of(skipped.begin(), skipped.end(),
                               [&](const auto& s) { return s.first == b; }))
                selected.push_back(k);
            }
            if (selected.empty())
              throw InputError(a->study + (skipped.empty()
                                               ? ": no runs selected (the series' backends and "
                                                 "--backend leave none)"
                                               : ": no runs left on this machine (backends "
                                                 "skipped above)"));

            const std::string out = a->out.empty() ? "runs/studies/" + study.name : a->out;
            if (a->list) {
              list_runs(study, selected, out);
              return static_cast<int>(kExitOk);
            }
            check_sweep_out(out, study);
            ensure_output_dir(out);
            const DirectoryLock lock(out);
            if (!a->quiet)
              std::fprintf(stderr,
                           "drumsim sweep: study '%s': %zu cases, %zu runs (backends x seeds), "
                           "%d at a time, into %s\n",
                           study.name.c_str(), study.points.size(), selected.size(), a->jobs,
                           out.c_str());

            const std::vector<double> load_at_start = load_average();
            std::signal(SIGINT, on_sweep_signal);
            std::signal(SIGTERM, on_sweep_signal);
            SweepOptions so;
            so.out_dir = out;
            so.jobs = a->jobs;
            so.quiet = a->quiet;
            so.stop = &g_sweep_stop;
            so.on_ready = [&] {
              write_file_atomic(out + "/study.json",
                                study_manifest(study, selected, skipped).dump(2) + "\n");
            };
            const std::string csv = out + "/results.csv";
            const SweepReport r = run_sweep(study, selected, so, [&](const SweepReport& now) {
              write_results_csv(csv, study, selected, now);
            });
            write_results_csv(csv, study, selected, r);
            const nlohmann::json timing = timing_record(r, a->jobs, load_at_start);
            write_file_atomic(out + "/timing.json", timing.dump(2) + "\n");

            const int done = r.reused + r.ran;
            if (!a->quiet)
              std::fprintf(stderr,
                           "drumsim sweep: %d of %zu runs done (%d now, %d resumed, %d from "
                           "before), %d failed, in %s wall, %s CPU; %s\n",
                           done, selected.size(), r.ran, r.resumed, r.reused, r.failed,
                           format_clock(r.wall_s).c_str(),
                           format_clock(timing["cpu_s"].get<double>()).c_str(), csv.c_str());
            if (r.stopped) {
              std::fprintf(stderr,
                           "drumsim sweep: interrupted; %d runs left (%d checkpointed). Continue "
                           "with the same command.\n",
                           r.pending + r.interrupted, r.checkpointed);
              return static_cast<int>(kExitInterrupted);
            }
            int code = r.failed > 0 ? kExitRuntime : kExitOk;
            if (r.failed > 0)
              std::fprintf(stderr, "drumsim sweep: %d runs failed (see the error column of %s)\n",
                           r.failed, csv.c_str());
            if (!a->no_plots && done > 0) code = std::max(code, plots(out, a->quiet, false));
            return code;
          }};
}

}  // namespace drumsim
