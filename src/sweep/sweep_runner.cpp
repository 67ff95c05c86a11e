#include "sweep/sweep_runner.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "cli/job.h"
#include "core/error.h"
#include "core/timestep.h"
#include "io/checkpoint.h"
#include "io/input_file.h"
#include "io/scene_io.h"
#include "sim/runner.h"

namespace drumsim {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Thrown from the settling progress callback to abandon settling on an interrupt.
struct SettleInterrupted {};

// What makes an earlier sweep's run directory this run's: the scene up to its name and
// analysis.alpha_trace_ids (which tablets alpha_trace.csv follows changes no statistic; its
// default changed on 2026-12-17, from [0, 1, 2] to [] = chosen, which made every earlier
// sweep's finished runs "another scene" and dropped their checkpoints).
std::uint64_t run_identity(const Scene& scene) {
  Scene traced_alike = scene;
  traced_alike.analysis.alpha_trace_ids.clear();
  return scene_identity(traced_alike);
}

// Runs whose settled packing is the same: equal scenes up to the drum speed (which only sets
// the Model's omega) as long as the speed does not change the automatic time step.
std::string packing_key(const Scene& scene) {
  Scene still = scene;
  still.drum.rpm = 0;
  char v[40];
  std::snprintf(v, sizeof v, "%.17g", reference_impact_speed(scene, 0.0));
  return std::to_string(scene_identity(still)) + "/" + v;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// What an earlier sweep left in a run's directory.
struct Found {
  enum Kind { kFresh, kDone, kResume } kind = kFresh;
  nlohmann::json summary;
  Scene scene;
  Prepared prepared;
  std::vector<std::uint8_t> payload;
  std::string note;  // why a checkpoint was not used
};

// A finished run's summary.json; InputError naming it when it cannot be read.
nlohmann::json read_run_summary(const std::string& dir) {
  std::ifstream in = open_input(dir + "/summary.json", "run's summary.json");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(dir + "/summary.json: unreadable (" + e.what() + "); delete the directory");
  }
}

// Whether a finished run's directory (its summary read) holds `run`: same scene, same backend.
bool same_run(const StudyRun& run, const std::string& dir, const nlohmann::json& summary) {
  const Scene done = load_scene(dir + "/scene.resolved.toml");
  return run_identity(done) == run_identity(run.scene) &&
         summary.value("backend", "") == run.backend;
}

Found inspect(const StudyRun& run, const std::string& dir) {
  Found f;
  if (fs::exists(dir + "/summary.json")) {
    f.summary = read_run_summary(dir);
    if (!same_run(run, dir, f.summary))
      throw InputError(dir + ": was run with another scene or backend than the study now asks for "
                       "(the study or --set changed); use a new --out directory or delete this one");
    f.kind = Found::kDone;
    return f;
  }
  if (fs::exists(dir + "/checkpoint.bin")) {
    try {
      std::string backend;
      f.payload = load_resume(dir, f.scene, f.prepared, backend);
      if (run_identity(f.scene) != run_identity(run.scene) || backend != run.backend)
        throw InputError("the checkpoint belongs to another scene or backend");
      f.kind = Found::kResume;
    } catch (const InputError& e) {
      f = Found{};
      f.note = std::string("checkpoint not usable, starting over: ") + e.what();
    }
  }
  return f;
}

// One settled packing shared by several runs.
struct Packing {
  enum State { kNone, kPreparing, kReady, kFailed } state = kNone;
  std::shared_ptr<const Prepared> prepared;
  std::string error;
  int users = 0;  // runs still to start from it
};

class Sweep {
 public:
  Sweep(const Study& study, const std::vector<int>& selected, const SweepOptions& o,
        const RunFinished& on_finished)
      : study_(study), selected_(selected), o_(o), on_finished_(on_finished),
        tty_(!o.quiet && isatty(STDERR_FILENO)) {
    report_.results.resize(selected.size());
    found_.resize(selected.size());
    keys_.resize(selected.size());
  }

  SweepReport run() {
    const auto t0 = Clock::now();
    classify();
    if (o_.on_ready) o_.on_ready();
    const int workers = std::max(1, std::min<int>(o_.jobs, static_cast<int>(queue_.size())));
    std::vector<std::thread> pool;
    for (int w = 0; w < workers && !queue_.empty(); ++w) pool.emplace_back([this] { work(); });
    {
      std::unique_lock lock(mutex_);
      while (exited_ != static_cast<int>(pool.size())) {
        draw_status();
        done_cv_.wait_for(lock, std::chrono::seconds(1));
      }
      clear_status();
    }
    for (auto& t : pool) t.join();
    report_.wall_s = seconds_since(t0);
    for (const RunResult& r : report_.results)
      if (r.status == RunStatus::kPending) ++report_.pending;
    report_.stopped = stopped();
    return report_;
  }

 private:
  bool stopped() const { return o_.stop && o_.stop->load(); }

  // Sorts the runs into done (reused), resumable and fresh; queues all but the done ones.
  void classify() {
    for (std::size_t i = 0; i < selected_.size(); ++i) {
      const StudyRun& run = study_.runs[selected_[i]];
      found_[i] = std::make_unique<Found>(inspect(run, o_.out_dir + "/" + run.dir));
      RunResult& r = report_.results[i];
      if (found_[i]->kind == Found::kDone) {
        r.status = RunStatus::kDone;
        r.reused = true;
        r.summary = std::move(found_[i]->summary);
        ++report_.reused;
        found_[i].reset();
        continue;
      }
      if (!found_[i]->note.empty())  // a checkpoint dropped: a warning, also with --quiet
        std::fprintf(stderr, "drumsim sweep: warning: %s: %s\n", run.dir.c_str(),
                     found_[i]->note.c_str());
      if (found_[i]->kind == Found::kFresh) {
        keys_[i] = packing_key(run.scene);
        ++packings_[keys_[i]].users;
      }
      queue_.push_back(static_cast<int>(i));
    }
    std::stable_sort(queue_.begin(), queue_.end(), [&](int a, int b) {
      return scheduled_before(study_.runs[selected_[a]], study_.runs[selected_[b]]);
    });
    total_ = static_cast<int>(selected_.size());
  }

  // The next run a worker can start: one that needs no settling, or whose packing is ready or
  // not yet claimed (the worker then settles it). Waits while only packings being settled by
  // other workers remain. Returns -1 when nothing is left or the sweep stops.
  int next(std::unique_lock<std::mutex>& lock, bool& settle) {
    for (;;) {
      if (stopped() || queue_.empty()) return -1;
      for (auto it = queue_.begin(); it != queue_.end(); ++it) {
        const int i = *it;
        Packing* p = keys_[i].empty() ? nullptr : &packings_[keys_[i]];
        if (p && p->state == Packing::kPreparing) continue;
        settle = p && p->state == Packing::kNone;
        if (settle) p->state = Packing::kPreparing;
        queue_.erase(it);
        return i;
      }
      work_cv_.wait_for(lock, std::chrono::milliseconds(200));  // also notices a stop
    }
  }

  void work() {
    std::unique_lock lock(mutex_);
    for (;;) {
      bool settle = false;
      const int i = next(lock, settle);
      if (i < 0) break;
      const StudyRun& run = study_.runs[selected_[i]];
      running_[i] = Clock::now();
      lock.unlock();
      RunResult r = execute(i, run, settle);
      lock.lock();
      running_.erase(i);
      finish(i, run, std::move(r));
    }
    ++exited_;
    work_cv_.notify_all();
    done_cv_.notify_all();
  }

  // Settles a packing (as the worker that claimed it) or takes the shared one.
  std::shared_ptr<const Prepared> packing(int i, const StudyRun& run, bool settle) {
    Packing& p = [&]() -> Packing& {
      std::lock_guard lock(mutex_);
      return packings_[keys_[i]];
    }();
    if (settle) {
      std::shared_ptr<const Prepared> made;
      std::string error;
      bool interrupted = false;
      try {
        made = std::make_shared<const Prepared>(prepare(run.scene, [this](double, double) {
          if (stopped()) throw SettleInterrupted{};
        }));
      } catch (const SettleInterrupted&) {
        interrupted = true;
      } catch (const std::exception& e) {
        error = e.what();
      }
      std::lock_guard lock(mutex_);
      p.state = made ? Packing::kReady : interrupted ? Packing::kNone : Packing::kFailed;
      p.prepared = made;
      p.error = error;
      work_cv_.notify_all();
    }
    std::lock_guard lock(mutex_);
    std::shared_ptr<const Prepared> mine = p.prepared;
    if (p.state == Packing::kFailed) throw InputError(p.error);
    if (--p.users == 0) p.prepared.reset();  // the last user frees it
    return mine;
  }

  RunResult execute(int i, const StudyRun& run, bool settle) {
    RunResult r;
    const auto t0 = Clock::now();
    const std::string dir = o_.out_dir + "/" + run.dir;
    JobOptions jo;
    jo.backend = run.backend;
    jo.out_dir = dir;
    jo.threads = 1;
    jo.progress = false;
    jo.quiet = true;
    jo.frames = false;
    jo.stop = o_.stop;
    try {
      nlohmann::json s;
      if (found_[i] && found_[i]->kind == Found::kResume) {
        Found& f = *found_[i];
        f.scene.name = run.scene.name;  // read back from scene.resolved.toml
        r.resumed = true;
        s = run_job(f.scene, f.prepared, jo, &f.payload);
      } else {
        std::shared_ptr<const Prepared> shared = packing(i, run, settle);
        if (!shared) return r;  // interrupted while settling: stays pending
        Prepared mine = *shared;
        mine.model = compile_model(run.scene, shared->model.radius, shared->timestep.dt);
        std::error_code ec;
        fs::remove_all(dir, ec);  // leftovers of a run that could not be continued
        s = run_job(run.scene, mine, jo);
      }
      if (s.value("interrupted", false)) {
        r.status = RunStatus::kInterrupted;
        r.checkpointed = s.value("checkpoint", false);
      } else {
        r.status = RunStatus::kDone;
        r.summary = std::move(s);
      }
    } catch (const std::exception& e) {
      r.status = RunStatus::kFailed;
      r.error = e.what();
    }
    found_[i].reset();
    r.wall_s = seconds_since(t0);
    return r;
  }

  // Records a finished run, prints its line and lets the caller rewrite results.
  void finish(int i, const StudyRun& run, RunResult r) {
    if (r.status == RunStatus::kPending) return;
    const char* what = "done";
    switch (r.status) {
      case RunStatus::kDone:
        ++report_.ran;
        report_.resumed += r.resumed;
        ++finished_;
        cost_done_[run.backend] += run.cost;
        wall_done_[run.backend] += r.wall_s;
        what = r.resumed ? "done (resumed)" : "done";
        break;
      case RunStatus::kFailed:
        ++report_.failed;
        ++finished_;
        what = "FAILED";
        break;
      case RunStatus::kInterrupted:
        ++report_.interrupted;
        report_.checkpointed += r.checkpointed;
        what = r.checkpointed ? "interrupted (checkpointed)" : "interrupted (no checkpoint)";
        break;
      case RunStatus::kPending: break;
    }
    report_.results[i] = std::move(r);
    const RunResult& res = report_.results[i];
    if (!o_.quiet) {
      clear_status();
      const std::string eta = tty_ || res.status == RunStatus::kInterrupted ? "" : eta_text();
      std::fprintf(stderr, "drumsim sweep: [%d/%d] %s %s %s seed %llu in %s%s%s%s%s\n",
                   finished_ + report_.reused, total_, what,
                   study_.points[run.point].id.c_str(), run.backend.c_str(),
                   static_cast<unsigned long long>(run.seed), format_clock(res.wall_s).c_str(),
                   eta.empty() ? "" : ", ETA ", eta.c_str(), res.error.empty() ? "" : ": ",
                   res.error.c_str());
      draw_status();
    }
    if (on_finished_) on_finished_(report_);
    done_cv_.notify_all();
  }

  // Seconds per unit of cost, from the finished runs of this backend (else of any).
  std::optional<double> seconds_per_cost(const std::string& backend) const {
    auto rate = [&](const std::string& b) -> std::optional<double> {
      const auto c = cost_done_.find(b);
      if (c == cost_done_.end() || c->second <= 0) return std::nullopt;
      return wall_done_.at(b) / c->second;
    };
    if (auto r = rate(backend)) return r;
    for (const auto& [b, c] : cost_done_)
      if (auto r = rate(b)) return r;
    return std::nullopt;
  }

  // Remaining work over the workers, from the measured throughput; "" before any run finished.
  std::string eta_text() const {
    double left = 0;
    for (int i : queue_) {
      const StudyRun& run = study_.runs[selected_[i]];
      const auto spc = seconds_per_cost(run.backend);
      if (!spc) return "";
      left += run.cost * *spc;
    }
    for (const auto& [i, t0] : running_) {
      const StudyRun& run = study_.runs[selected_[i]];
      const auto spc = seconds_per_cost(run.backend);
      if (!spc) return "";
      left += std::max(0.0, run.cost * *spc - seconds_since(t0));
    }
    const int lanes = std::max(1, std::min<int>(o_.jobs, static_cast<int>(queue_.size() + running_.size())));
    return format_clock(left / lanes);
  }

  void draw_status() {
    if (!tty_) return;
    const std::string eta = eta_text();
    std::fprintf(stderr, "\r\033[K[sweep] %d/%d runs done (%d reused), %zu running, %d failed, "
                 "elapsed %s, ETA %s",
                 report_.ran + report_.reused, total_, report_.reused, running_.size(),
                 report_.failed, format_clock(seconds_since(start_)).c_str(),
                 eta.empty() ? "--:--" : eta.c_str());
    std::fflush(stderr);
    status_shown_ = true;
  }
  void clear_status() {
    if (!status_shown_) return;
    std::fprintf(stderr, "\r\033[K");
    status_shown_ = false;
  }

  const Study& study_;
  const std::vector<int>& selected_;
  const SweepOptions& o_;
  const RunFinished& on_finished_;
  const bool tty_;
  const Clock::time_point start_ = Clock::now();

  std::mutex mutex_;
  std::condition_variable work_cv_, done_cv_;
  SweepReport report_;
  std::vector<std::unique_ptr<Found>> found_;
  std::vector<std::string> keys_;               // packing key of fresh runs
  std::map<std::string, Packing> packings_;
  std::vector<int> queue_;                      // runs not yet started, longest first
  std::map<int, Clock::time_point> running_;
  std::map<std::string, double> cost_done_, wall_done_;  // per backend
  int total_ = 0, finished_ = 0, exited_ = 0;
  bool status_shown_ = false;
};

}  // namespace

const char* run_dir_state(const StudyRun& run, const std::string& dir) {
  if (fs::exists(dir + "/summary.json")) {
    try {
      return same_run(run, dir, read_run_summary(dir)) ? "done" : "done, but not this run";
    } catch (const std::exception&) {
      return "unreadable";
    }
  }
  return fs::exists(dir + "/checkpoint.bin") ? "checkpointed" : "to do";
}

SweepReport run_sweep(const Study& study, const std::vector<int>& selected,
                      const SweepOptions& options, const RunFinished& on_finished) {
  Sweep sweep(study, selected, options, on_finished);
  return sweep.run();
}

}  // namespace drumsim
