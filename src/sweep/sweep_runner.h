// Runs a study's runs with a pool of workers, each run one single-threaded job (cli/job.h).
//
// Design.
// - Done is a file: a run is done when its summary.json exists (written atomically, last). A
//   later sweep over the same directory reuses it — after checking that the scene it recorded is
//   the scene the study asks for now, so a changed study never mixes old and new results.
// - Interrupts: the stop flag ends every running job at its next step; a job that can checkpoint
//   leaves checkpoint.bin, and the next sweep continues it from there (bit-identical), otherwise
//   the run starts over. Settling in progress is abandoned.
// - Shared packings: settling does not depend on the drum speed or the backend, so all runs that
//   differ only in those share one settled packing per seed (prepared once, by the first worker
//   that needs it; the others take different work meanwhile). The result is bit-identical to a
//   separate `drumsim run` of each case; it only saves the settling time.
// - Order: longest first (estimated tablets x steps), which shortens the whole sweep.
// - Progress: a status line with ETA on stderr when it is a terminal, one line per finished run
//   otherwise. The ETA uses the throughput measured on finished runs, per backend.
#pragma once
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sweep/study.h"

namespace drumsim {

struct SweepOptions {
  std::string out_dir;
  int jobs = 1;
  bool quiet = false;
  const std::atomic<bool>* stop = nullptr;
  // Called once the output directory has been checked against the study, before any run.
  std::function<void()> on_ready;
};

enum class RunStatus { kPending, kDone, kFailed, kInterrupted };

struct RunResult {
  RunStatus status = RunStatus::kPending;
  bool reused = false;    // done by an earlier sweep
  bool resumed = false;   // continued from a checkpoint in this sweep
  bool checkpointed = false;  // interrupted with a checkpoint (Bullet and LIGGGHTS cannot)
  std::string error;      // when failed
  nlohmann::json summary; // summary.json when done
  double wall_s = 0;      // spent on it in this sweep [s]
};

struct SweepReport {
  std::vector<RunResult> results;  // indexed like the `runs` given to run_sweep
  int reused = 0, ran = 0, resumed = 0, failed = 0, interrupted = 0, pending = 0;
  int checkpointed = 0;  // of the interrupted ones
  double wall_s = 0;
  bool stopped = false;
};

// Called (under a lock) whenever a run finishes, e.g. to rewrite results.csv.
using RunFinished = std::function<void(const SweepReport&)>;

// Runs study.runs[i] for every i in `selected`. The report's results are indexed like
// `selected`.
SweepReport run_sweep(const Study& study, const std::vector<int>& selected,
                      const SweepOptions& options, const RunFinished& on_finished = {});

// What `drumsim sweep --list` shows for a run's directory: "done", "checkpointed", "to do", or
// "done, but not this run" when its summary is of another scene or backend than the study now
// asks for (which the sweep itself refuses).
const char* run_dir_state(const StudyRun& run, const std::string& dir);

}  // namespace drumsim
