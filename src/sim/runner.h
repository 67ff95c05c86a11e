// The rotation phase: steps a backend over simulation.duration and calls observers at their
// intervals (trajectory, analysis samples, frames). Observers read the State; they never see
// the backend.
#pragma once
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "backends/backend.h"
#include "core/blob.h"
#include "core/model.h"
#include "core/scene.h"

namespace drumsim {

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // Interval between calls of on_sample [s]; <= 0 means never (only start/finish).
  virtual double interval() const = 0;
  // Whether on_sample also sees the run's last state when the interval does not divide the
  // run (so a trajectory and the analysis end at T0, not up to an interval before it).
  virtual bool samples_the_end() const { return false; }
  virtual void on_start(const Model&, const State&) {}
  virtual void on_sample(const Model& model, const State& state) = 0;
  // Called once after the last step; writes the observer's files into `dir` and adds its
  // fields to the summary.
  virtual void on_finish(const Model&, const State&, const std::string& dir,
                         nlohmann::json& summary) = 0;

  // Checkpoints. An observer that keeps state across samples saves it here, so a resumed run
  // continues exactly; one that cannot says so and checkpointing is refused.
  virtual const char* name() const = 0;
  virtual bool can_checkpoint() const { return false; }
  virtual void save(BlobWriter&) {}
  virtual void load(BlobReader&) {}
  // The run was interrupted: keep partial files for a later resume instead of deleting them.
  virtual void suspend() {}
};

struct RunStats {
  std::int64_t steps = 0;
  double simulated_s = 0;
  double wall_s = 0;  // this call's loop: the steps and the observers' samples (analysis,
                      // trajectory, frames, checkpoints); not the settling before it
  double particle_steps_per_s = 0;  // the backend's own steps (Backend::own_steps) per wall s
  std::int64_t own_steps = 0;        // the backend's own steps in this call
  bool interrupted = false;
};

struct RunOptions {
  bool progress = true;              // progress line on stderr (only when it is a terminal)
  std::string label = "run";
  const std::atomic<bool>* stop = nullptr;  // set asynchronously to stop after the current step
};

// Runs rotation until state.step reaches round(duration / dt) (a resumed state continues where
// it stopped). Observers get on_start, then on_sample at step 0 (not when resuming), whenever
// the step count reaches a multiple of round(interval / dt), and at the last step when they
// samples_the_end() and it is no such multiple.
RunStats run_rotation(const Model& model, State& state, Backend& backend, double duration,
                      const std::vector<RunObserver*>& observers, const RunOptions& options);

// "1:23" style duration for progress lines.
std::string format_clock(double seconds);

}  // namespace drumsim
