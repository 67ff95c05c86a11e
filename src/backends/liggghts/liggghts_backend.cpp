#include "backends/liggghts/liggghts_backend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <thread>

#include "backends/liggghts/deck.h"
#include "core/overlap_scan.h"
#include "backends/liggghts/process.h"
#include "core/error.h"
#include "io/lammps_dump.h"

namespace drumsim {
namespace {

namespace fs = std::filesystem;
using namespace liggghts;

constexpr const char* kInstallHint =
    "install it with `apt-get install liggghts` (Debian/Ubuntu; tools/install-deps.sh does it) "
    "or set DRUMSIM_LIGGGHTS to a liggghts binary; or only write the deck with "
    "`drumsim run --backend liggghts --export-only` and run it elsewhere (docs/liggghts.md)";

// q <- exp(1/2 w dt) q: rotation by |w| dt about w.
void rotate_quaternion(double* q, const double* w, double dt) {
  const double wn = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  if (wn * dt == 0) return;
  const double half = 0.5 * wn * dt, s = std::sin(half) / wn, c = std::cos(half);
  const double rw = c, rx = s * w[0], ry = s * w[1], rz = s * w[2];
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  q[0] = rw * qw - rx * qx - ry * qy - rz * qz;
  q[1] = rw * qx + rx * qw + ry * qz - rz * qy;
  q[2] = rw * qy - rx * qz + ry * qw + rz * qx;
  q[3] = rw * qz + rx * qy - ry * qx + rz * qw;
}

class LiggghtsBackend final : public Backend {
 public:
  explicit LiggghtsBackend(const BackendOptions& o) : opt_(o.liggghts) {}
  std::string_view name() const override { return "liggghts"; }
  void check_settings(const Model& model) const override { check_supported(model); }

  void init(const Model& model, const State& state) override {
    if (opt_.work_dir.empty()) throw InputError("--backend liggghts needs a work directory");
    if (opt_.procs < 1) throw InputError("--procs must be at least 1");
    total_ = opt_.total_steps;
    every_ = opt_.frame_every > 0 ? std::min(opt_.frame_every, total_) : total_;
    dir_ = opt_.work_dir;

    // Rows in LIGGGHTS id order (dumps are sorted by id).
    row_of_rank_.resize(state.n);
    std::iota(row_of_rank_.begin(), row_of_rank_.end(), 0);
    std::sort(row_of_rank_.begin(), row_of_rank_.end(),
              [&](int a, int b) { return state.id[a] < state.id[b]; });
    if (state.n > 0 && state.id[row_of_rank_[0]] < 0)
      throw InputError("--backend liggghts needs tablet ids >= 0 (LIGGGHTS ids = id + 1)");

    DeckSpec spec;
    spec.title = opt_.title.empty() ? "drumsim" : opt_.title;
    spec.total_steps = total_;
    spec.dump_every = every_;
    spec.walls = opt_.walls;
    spec.procs = opt_.procs;
    const std::vector<DeckFile> files = build_deck(model, state, spec);
    // The programs first: a run refused for want of them must not have replaced the deck of
    // an earlier run in this directory.
    std::string exe, mpirun;
    if (!opt_.export_only) {
      if (const std::string why = liggghts_missing(); !why.empty()) throw InputError(why);
      exe = find_liggghts();
      if (opt_.procs > 1) {
        mpirun = find_mpirun();
        if (mpirun.empty())
          throw InputError("--procs " + std::to_string(opt_.procs) +
                           " needs `mpirun` on PATH (apt-get install openmpi-bin) or "
                           "DRUMSIM_MPIRUN; or use --procs 1");
      }
    }
    clear_work_dir();
    write_deck(files, dir_);

    start_time_ = state.time;
    start_step_ = state.step;
    start_angle_ = state.drum_angle;
    omega_prev_ = state.omega;
    done_ = 0;
    max_overlap_ = 0;
    if (opt_.export_only) return;

    // Start LIGGGHTS on the deck.
    process_.start(command_line(exe, mpirun, opt_.procs, kDeckFile, kLogFile), dir_,
                   kScreenFile, launch_environment(opt_.procs));
  }

  void step(const Model& model, State& s, int n_steps) override {
    if (opt_.export_only)
      throw RunError("--export-only: the deck was written to " + dir_ + " and nothing was run");
    const std::int64_t target = done_ + n_steps;
    if (target > total_ || (target % every_ != 0 && target != total_))
      throw RunError("liggghts backend: step " + std::to_string(target) +
                     " is not a dumped frame (frames every " + std::to_string(every_) +
                     " steps up to " + std::to_string(total_) + ")");
    wait_for_frame(target);
    replay_frame(model, s, target);
    done_ = target;
    if (!opt_.keep_dumps) remove_replayed(target);
  }

  double max_overlap_ratio() const override { return max_overlap_; }

 private:
  std::string frame_file(std::int64_t step) const { return dir_ + "/" + dump_path(step); }

  // Blocks until the frame at `target` is complete: the next frame exists or LIGGGHTS ended.
  void wait_for_frame(std::int64_t target) {
    const std::string file = frame_file(target);
    const std::string next =
        target < total_ ? frame_file(std::min(total_, (target / every_ + 1) * every_)) : "";
    auto pause = std::chrono::microseconds(500);
    for (;;) {
      const bool alive = process_.running();
      if (!alive && process_.exit_code() != 0)
        throw RunError("liggghts failed (exit code " + std::to_string(process_.exit_code()) +
                       "); the end of " + dir_ + "/" + kScreenFile + ":\n" +
                       tail_of_file(dir_ + "/" + kScreenFile, 12));
      if (fs::exists(file) && (!alive || (!next.empty() && fs::exists(next)))) return;
      if (!alive)
        throw RunError("liggghts ended without writing " + file + "; see " + dir_ + "/" +
                       kLogFile);
      std::this_thread::sleep_for(pause);
      pause = std::min(pause * 2, std::chrono::microseconds(20000));
    }
  }

  // Reads one frame into the State (rows matched by id) and checks it.
  void replay_frame(const Model& model, State& s, std::int64_t target) {
    const std::string file = frame_file(target);
    bool seen = false;
    auto on_frame = [&](const Frame& f) {
      if (static_cast<int>(f.id.size()) != s.n || f.vel.empty() || f.omega.empty())
        throw RunError(file + ": expected " + std::to_string(s.n) +
                       " tablets with velocities, got " + std::to_string(f.id.size()));
      for (int k = 0; k < s.n; ++k) {
        const int i = row_of_rank_[k];
        if (f.id[k] != s.id[i] + kIdOffset)
          throw RunError(file + ": atom ids do not match the tablets (row " +
                         std::to_string(k) + ")");
        for (int d = 0; d < 3; ++d) {
          s.pos[3 * i + d] = f.pos[3 * k + d];
          s.vel[3 * i + d] = f.vel[3 * k + d];
          s.omega[3 * i + d] = f.omega[3 * k + d];
          if (!std::isfinite(s.pos[3 * i + d]) || !std::isfinite(s.vel[3 * i + d]))
            fail(s, target, "tablet " + std::to_string(s.id[i]) +
                                " has a non-finite position or velocity");
        }
      }
      seen = true;
    };
    try {
      read_lammps_dump(file, on_frame);  // frames come sorted by id
    } catch (const InputError& e) {
      throw RunError(std::string("liggghts wrote a malformed frame: ") + e.what());
    }
    if (!seen) throw RunError(file + ": no frame in the file");

    // Orientation: trapezoid rule on the angular velocity between the two frames.
    const double span = static_cast<double>(target - done_) * model.dt;
    for (int i = 0; i < s.n; ++i) {
      double w[3];
      for (int d = 0; d < 3; ++d) w[d] = 0.5 * (omega_prev_[3 * i + d] + s.omega[3 * i + d]);
      rotate_quaternion(&s.quat[4 * i], w, span);
    }
    omega_prev_ = s.omega;
    s.step = start_step_ + target;
    s.time = start_time_ + static_cast<double>(target) * model.dt;
    s.drum_angle = start_angle_ + model.omega * static_cast<double>(target) * model.dt;

    // Instability guard, as in the DEM kernel (on the replayed frames only).
    const OverlapScan o = scanner_.scan(model, s.pos.data());
    max_overlap_ = std::max(max_overlap_, o.ratio);
    if (o.ratio > model.max_overlap) {
      const std::string who = o.j >= 0 ? "tablets " + std::to_string(s.id[o.i]) + " and " +
                                             std::to_string(s.id[o.j])
                                       : "tablet " + std::to_string(s.id[o.i]) + " and a wall";
      char buf[160];
      std::snprintf(buf, sizeof buf, " overlap by %.3g %% of the radius (limit %.3g %%)",
                    100 * o.ratio, 100 * model.max_overlap);
      fail(s, target, who + buf);
    }
    for (int i = 0; i < s.n; ++i)
      if (drum_exit(model, s.pos[3 * i], s.pos[3 * i + 1], s.pos[3 * i + 2]) ==
          DrumExit::kOpenEnd) {
        process_.stop();
        throw RunError("liggghts: " + fell_out_message(model, s.id[i], s.time, s.pos[3 * i + 2]));
      }
  }

  [[noreturn]] void fail(const State& s, std::int64_t target, const std::string& what) {
    process_.stop();
    char buf[128];
    std::snprintf(buf, sizeof buf, "unstable at step %lld (t = %.6f s) in LIGGGHTS: ",
                  static_cast<long long>(start_step_ + target), s.time);
    throw RunError(buf + what + ". Try a smaller simulation.dt.");
  }

  // Deletes every frame up to `target` except the last one of the run.
  void remove_replayed(std::int64_t target) {
    std::error_code ec;
    for (std::int64_t k = removed_upto_; k <= target; k += every_)
      if (k != total_) fs::remove(frame_file(k), ec);
    removed_upto_ = (target / every_ + 1) * every_;
  }

  // The work directory (<run>/liggghts) is this backend's own: an earlier deck's dumps,
  // meshes and logs go before the new deck is written (a primitive-wall export after a mesh one
  // left the mesh and the old log beside the new deck).
  void clear_work_dir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  LiggghtsOptions opt_;
  std::string dir_;
  std::int64_t total_ = 0, every_ = 0, done_ = 0, removed_upto_ = 0;
  std::int64_t start_step_ = 0;
  double start_time_ = 0, start_angle_ = 0;
  std::vector<int> row_of_rank_;     // State row of the k-th smallest id (n)
  PageVector<double> omega_prev_;    // angular velocities of the previous frame (n x 3)
  double max_overlap_ = 0;
  OverlapScanner scanner_;
  Process process_;
};

}  // namespace

std::unique_ptr<Backend> make_liggghts_backend(const BackendOptions& options) {
  return std::make_unique<LiggghtsBackend>(options);
}

std::string liggghts_missing() {
  if (!liggghts::find_liggghts().empty()) return "";
  const char* env = std::getenv("DRUMSIM_LIGGGHTS");
  return (env && *env
              ? "DRUMSIM_LIGGGHTS=" + std::string(env) + " is not an executable; unset it, or "
              : std::string("LIGGGHTS is not installed (no `liggghts` on PATH); ")) +
         kInstallHint;
}

bool liggghts_available() { return liggghts_missing().empty(); }

}  // namespace drumsim
