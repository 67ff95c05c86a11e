#include "cli/job.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "backends/backend.h"
#include "cli/observers.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/scene_io.h"
#include "io/tablet_csv.h"
#include "sim/runner.h"

namespace drumsim {

void ensure_output_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(dir + ": cannot create output directory" +
                     (ec ? ": " + ec.message() : std::string()));
  if (access(dir.c_str(), W_OK) != 0)
    throw InputError(dir + ": output directory is not writable");
}

Prepared prepare_with_progress(const Scene& scene, bool progress, bool quiet) {
  const bool show = progress && !quiet && isatty(STDERR_FILENO);
  auto last = std::chrono::steady_clock::now();
  Prepared p = prepare(scene, [&](double t, double vmax) {
    const auto now = std::chrono::steady_clock::now();
    if (!show || now - last < std::chrono::milliseconds(500)) return;
    last = now;
    std::fprintf(stderr, "\r[settle] t = %.2f s  fastest tablet %.4f m/s (rest < %.3f) ", t,
                 vmax, kRestSpeed);
    std::fflush(stderr);
  });
  if (show) std::fprintf(stderr, "\n");
  if (!quiet) {
    std::fprintf(stderr, "drumsim: %d tablets, %s\n", p.model.n, p.timestep.describe().c_str());
    if (p.settle.performed)
      std::fprintf(stderr,
                   "drumsim: settled in %.2f s (%s, fastest %.4f m/s); settled bulk fill %.3f\n",
                   p.settle.time, p.settle.at_rest ? "at rest" : "NOT at rest: time limit",
                   p.settle.max_speed, p.settle.fill_fraction);
  }
  return p;
}

nlohmann::json run_job(const Scene& scene, const Prepared& prepared, const JobOptions& o) {
  ensure_output_dir(o.out_dir);
  const std::string dir = o.out_dir;
  Model model = prepared.model;
  State state = prepared.state;

  BackendOptions bopt;
  bopt.threads = o.threads;
  bopt.bullet = scene.bullet;
  auto backend = make_backend(o.backend, bopt);
  backend->init(model, state);

  ObserverSet observers = make_observers(scene, model, dir, o);
  RunOptions ropt;
  ropt.progress = o.progress && !o.quiet;
  ropt.label = std::string(backend->name());
  ropt.stop = o.stop;
  const RunStats stats =
      run_rotation(model, state, *backend, scene.simulation.duration, observers.list(), ropt);

  nlohmann::json summary;
  summary["scene"] = scene.name;
  summary["backend"] = std::string(backend->name());
  summary["n_tablets"] = model.n;
  summary["dt_s"] = model.dt;
  summary["dt_auto"] = prepared.timestep.automatic;
  summary["dt_over_rayleigh"] = model.dt / prepared.timestep.rayleigh;
  summary["dt_over_contact_time"] = model.dt / prepared.timestep.contact_time;
  summary["steps"] = stats.steps;
  summary["simulated_s"] = stats.simulated_s;
  summary["wall_s"] = stats.wall_s;
  summary["particle_steps_per_s"] = stats.particle_steps_per_s;
  summary["threads"] = o.threads;
  summary["interrupted"] = stats.interrupted;
  summary["settled"] = prepared.settle.performed;
  summary["settle_time_s"] = prepared.settle.time;
  summary["settle_at_rest"] = prepared.settle.at_rest;
  summary["settle_wall_s"] = prepared.settle.wall_s;
  summary["settled_fill_fraction"] =
      prepared.settle.performed ? prepared.settle.fill_fraction : bed_fill_fraction(model, prepared.state);
  summary["max_overlap_ratio"] = std::max(backend->max_overlap_ratio(), 0.0);
  summary["rpm"] = scene.drum.rpm;
  summary["tablet_diameter_m"] = scene.tablets.diameter;
  summary["seed"] = scene.simulation.seed;
  observers.finish(model, state, dir, summary);

  write_file_atomic(dir + "/scene.resolved.toml", scene_to_toml(scene));
  write_initial_csv(dir + "/initial.csv", prepared.state, prepared.model);
  write_file_atomic(dir + "/summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace drumsim
