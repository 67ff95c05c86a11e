#include "sim/runner.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace drumsim {

std::string format_clock(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

RunStats run_rotation(const Model& model, State& state, Backend& backend, double duration,
                      const std::vector<RunObserver*>& observers, const RunOptions& opt) {
  using clock = std::chrono::steady_clock;
  const std::int64_t total = std::max<std::int64_t>(1, std::llround(duration / model.dt));
  std::vector<std::int64_t> every(observers.size(), 0);
  for (std::size_t k = 0; k < observers.size(); ++k) {
    const double iv = observers[k]->interval();
    every[k] = iv > 0 ? std::max<std::int64_t>(1, std::llround(iv / model.dt)) : 0;
  }
  const bool fresh = state.step == 0;
  for (RunObserver* o : observers) o->on_start(model, state);
  for (std::size_t k = 0; k < observers.size() && fresh; ++k)
    if (every[k]) observers[k]->on_sample(model, state);

  const bool show = opt.progress && isatty(STDERR_FILENO);
  RunStats stats;
  const auto t0 = clock::now();
  auto last_print = t0;
  const std::int64_t start_step = state.step;
  // The backend's own steps since this call began (the run's steps unless it takes its own).
  const std::int64_t own0 = backend.own_steps();
  auto own_steps = [&] {
    return own0 < 0 ? state.step - start_step : backend.own_steps() - own0;
  };
  while (state.step < total) {
    // Advance to the next observer event (or the end).
    const std::int64_t done = state.step;
    std::int64_t next = total;
    for (std::int64_t e : every)
      if (e) next = std::min(next, (done / e + 1) * e);
    backend.step(model, state, static_cast<int>(next - done));
    const std::int64_t now_done = state.step;
    for (std::size_t k = 0; k < observers.size(); ++k)
      if (every[k] && (now_done % every[k] == 0 ||
                       (now_done == total && observers[k]->samples_the_end())))
        observers[k]->on_sample(model, state);

    const auto now = clock::now();
    if (show && (now - last_print > std::chrono::milliseconds(500) || now_done == total)) {
      last_print = now;
      const double wall = std::chrono::duration<double>(now - t0).count();
      const double frac = static_cast<double>(now_done) / total;
      const double frac_here = static_cast<double>(now_done - start_step) / (total - start_step);
      const double rate = wall > 0 ? model.n * static_cast<double>(own_steps()) / wall : 0;
      std::fprintf(stderr, "\r[%s] t = %.2f / %.2f s  %3.0f %%  ETA %s  %.2f M particle-steps/s ",
                   opt.label.c_str(), now_done * model.dt, total * model.dt, 100 * frac,
                   format_clock(frac_here > 0 ? wall * (1 - frac_here) / frac_here : NAN).c_str(), rate * 1e-6);
      std::fflush(stderr);
    }
    if (opt.stop && opt.stop->load()) {
      stats.interrupted = true;
      break;
    }
  }
  if (show) std::fprintf(stderr, "\n");
  stats.steps = state.step - start_step;
  stats.simulated_s = stats.steps * model.dt;
  stats.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
  stats.own_steps = own_steps();
  stats.particle_steps_per_s =
      stats.wall_s > 0 ? model.n * static_cast<double>(stats.own_steps) / stats.wall_s : 0;
  return stats;
}

}  // namespace drumsim
