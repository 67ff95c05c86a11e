// The paper's DEM kernel.
//
// Integration: velocity Verlet in the LAMMPS/LIGGGHTS form (half kick, drift, forces, half
// kick): second order in positions, symplectic for conservative forces; the dashpot and the
// tangential spring see the half-step velocities. Orientations: q += dt/2 (0, w) q, renormalised
// on every 16th step.
//
// One sweep per step. Every listed pair (i, j) has i < j (the neighbour list is a half list in
// the backend's cell order), so the tablets are swept in increasing index: row i's pairs are
// computed and their forces added to i and subtracted from j (Newton's third law), and then
// tablet i is complete: no later row touches it. Its walls are added and it is integrated at
// once (second half kick of this step and, fused with it, the first half kick and drift of the
// next), while its data is in cache. Each tablet's force is thus the sum of its contacts in
// increasing pair index, then its walls.
//
// Threads and determinism: one OpenMP region spans all steps of a call. Thread t sweeps a
// contiguous range of tablets. Pairs whose partner lies in a later thread's range ("cross
// pairs") are computed into a small buffer by thread t + 1, first thing in the step, and flagged
// ready. Each thread first waits for the lower threads' cross pairs and adds those its tablets
// are partners of (they come from lower rows, so they are the first terms of those sums), then
// sweeps its range, taking its own cross pairs from the buffer at their place in the sequence
// (waiting for them, if need be, only at the first row that has one). Every tablet's force is the
// same sum in the same order at any thread count and any partition: 1 and N threads give
// bit-identical states. One barrier per step; the flags are release/acquire atomics. Why it is
// safe: thread t + 1 reads only tablets that own or partner a cross pair of thread t; thread t
// moves none of its own before it has waited for them, and later threads wait for all lower
// threads' flags before they move anything. The split between threads is
// chosen at each neighbour-list build, in proportion to the speed each thread showed (see
// partition()).
//
// What crosses between cores: thread t + 1 reads thread t's boundary rows not in place but from
// an export buffer that thread t fills as it drifts those rows, and it hands its results over
// the same way, both with non-temporal stores (stream()): the lines go to memory and leave no
// copy in the writer's cache, so the reader fetches them from memory instead of from the other
// core, and the writer never has to take a line back from the reader before writing it again
// (see export_row_).
//
// Contacts are computed in batches (ContactBatch): a block's touching pairs are copied into
// arrays and one loop, which the compiler vectorises, runs the contact law over them.
#include <omp.h>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "backends/dem/contact_law.h"
#include "backends/dem/dem_backend.h"
#include "backends/dem/neighbor_list.h"
#include "backends/dem/spin_barrier.h"
#include "core/error.h"

namespace drumsim {
namespace {

using dem::ContactCoefficients;
using dem::ContactForce;
using dem::contact_coefficients;
using dem::hertz_mindlin;

// Wall slots per tablet (Model's): 0 = cylinder, 1 = end wall z = -L/2, 2 = end wall z = +L/2,
// 3.. planes.
constexpr int kCylinder = Model::kCylinder, kEndLow = Model::kEndLow, kEndHigh = Model::kEndHigh,
              kFirstPlane = Model::kFirstPlane;
// Per-tablet arrays of doubles the backend renumbers at a build (DemBackend::per_tablet_arrays).
constexpr std::size_t kTabletArrays = 11;

// What stopped a step (first failure in tablet order), reported after the parallel region.
struct Failure {
  int kind = 0;  // 0 none, 1 overlap, 2 non-finite, 3 through the drum wall, 4 out of an open end
  int i = -1, j = -1;
  double value = 0;
  // Place in (tablet, pair) order: owner i, then the pair index; a tablet's own checks (walls,
  // non-finite, outside) after its pairs. The smallest wins, whichever thread saw it.
  std::int64_t key = INT64_MAX;
};

inline std::int64_t failure_key(int i, int sub) {
  return (static_cast<std::int64_t>(i) << 32) + static_cast<std::uint32_t>(sub);
}

// A touching cross pair's result in cross_result_: the force on the pair's owner, then the
// couple n x F_t.
constexpr int kCrossResult = 6;
// An owner row in the export buffer (export_): position, velocity, spin.
constexpr int kExportRow = 9;

// A store that bypasses the cache (x86-64 MOVNTI): for lines another core reads next. Others
// see it only after fence_streams() and a release store.
inline void stream(double* p, double v) {
#if defined(__x86_64__)
  long long bits;
  std::memcpy(&bits, &v, sizeof bits);
  _mm_stream_si64(reinterpret_cast<long long*>(p), bits);
#else
  *p = v;
#endif
}
inline void fence_streams() {
#if defined(__x86_64__)
  _mm_sfence();
#endif
}

// Touching pairs in structure-of-arrays form for the vectorised contact kernel (contact_batch),
// and the pairs of a sweep in pair order (pending: computed here, or a cross pair). kBatch slots;
// one batch per thread.
constexpr int kBatch = 32;
struct Pending {
  int k, i, j;
  int slot;   // its slot in the batch, or -1: a cross pair computed by the next thread
  int cross;  // cross pairs: computed here (slot >= 0), the cross-pair slot c (its spring);
              // computed by the next thread (slot -1), its result's index in cross_result_
};
struct alignas(kPageBytes) ContactBatch {  // pages of its own: written per pair by one thread
  // In: offset d = x_j - x_i, |d|^2, r_i + r_j; v_i - v_j; w_i r_i + w_j r_j; the spring (also
  // out); the coefficients. Out: force on i, couple n x F_t, overlap / min radius. The arrays
  // live in one heap block per batch, each on whole cache lines, reached through ptr[]: GCC does
  // not vectorise stores into arrays it sees as members of one object, and two threads' batches
  // must not share a line (they are written per pair).
  enum Field {
    kDx, kDy, kDz, kDist2, kVx, kVy, kVz, kWx, kWy, kWz, kSx, kSy, kSz,  // per pair
    kCut, kKn, kEtaN0, kKt0, kEtaT0, kMu, kInvRMin,  // per pair, or constant: see uniform
    kFx, kFy, kFz, kCx, kCy, kCz, kRatio, kFields
  };
  // All tablets alike: the contact distance and coefficients are the same for every pair and
  // stay filled in (set_uniform); only the per-pair fields are written per pair.
  bool uniform = false;
  double radius = 0, cut = 0;  // uniform: every tablet's radius, and 2 radius
  double* ptr[kFields] = {};  // field f's kBatch values, in storage
  void set_uniform(bool on, double cut_distance, const ContactCoefficients& c) {
    uniform = on;
    if (!on) return;
    cut = cut_distance;
    radius = 0.5 * cut_distance;
    const double values[] = {cut_distance, c.kn, c.eta_n0, c.kt0, c.eta_t0, c.mu, c.inv_r_min};
    for (int f = kCut; f < kFx; ++f) std::fill(ptr[f], ptr[f] + kBatch, values[f - kCut]);
  }
  double* at(Field f) { return ptr[f]; }
  ContactBatch() : storage(kFields * kBatch + 2 * kLine, 0.0) {
    // The first line-aligned element, and a line of padding after the last array.
    const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(storage.data());
    double* base = storage.data() + ((kLine * sizeof(double) - a % 64) % 64) / sizeof(double);
    for (int f = 0; f < kFields; ++f) ptr[f] = base + static_cast<std::ptrdiff_t>(f) * kBatch;
  }
  ContactBatch(const ContactBatch&) = delete;  // ptr points into storage
  ContactBatch& operator=(const ContactBatch&) = delete;
  static constexpr int kLine = 64 / sizeof(double);
  static_assert(kBatch % kLine == 0, "each array fills whole cache lines");
  PageVector<double> storage;
  int m = 0;  // slots in use
  Pending pending[2 * kBatch];
  int np = 0;  // pending entries
  bool full() const { return m == kBatch || np == 2 * kBatch; }
};

// Hertz-Mindlin for the batch's m pairs: the scalar contact law per slot, which the compiler
// turns into packed arithmetic across slots (no branches, no calls, non-overlapping arrays).
// Packed and scalar IEEE arithmetic round alike, so a pair gets the same bits in any slot.
__attribute__((target_clones("avx512f", "avx2", "default")))
void contact_batch(ContactBatch& b, double dt, SlipDirection slip) {
  const int m = b.m;
  const double* __restrict dx = b.at(ContactBatch::kDx);
  const double* __restrict dy = b.at(ContactBatch::kDy);
  const double* __restrict dz = b.at(ContactBatch::kDz);
  const double* __restrict dist2 = b.at(ContactBatch::kDist2);
  const double* __restrict cut = b.at(ContactBatch::kCut);
  const double* __restrict vx = b.at(ContactBatch::kVx);
  const double* __restrict vy = b.at(ContactBatch::kVy);
  const double* __restrict vz = b.at(ContactBatch::kVz);
  const double* __restrict wx = b.at(ContactBatch::kWx);
  const double* __restrict wy = b.at(ContactBatch::kWy);
  const double* __restrict wz = b.at(ContactBatch::kWz);
  const double* __restrict kn = b.at(ContactBatch::kKn);
  const double* __restrict eta_n0 = b.at(ContactBatch::kEtaN0);
  const double* __restrict kt0 = b.at(ContactBatch::kKt0);
  const double* __restrict eta_t0 = b.at(ContactBatch::kEtaT0);
  const double* __restrict mu = b.at(ContactBatch::kMu);
  const double* __restrict inv_r_min = b.at(ContactBatch::kInvRMin);
  double* __restrict sx = b.at(ContactBatch::kSx);
  double* __restrict sy = b.at(ContactBatch::kSy);
  double* __restrict sz = b.at(ContactBatch::kSz);
  double* __restrict fx = b.at(ContactBatch::kFx);
  double* __restrict fy = b.at(ContactBatch::kFy);
  double* __restrict fz = b.at(ContactBatch::kFz);
  double* __restrict cx = b.at(ContactBatch::kCx);
  double* __restrict cy = b.at(ContactBatch::kCy);
  double* __restrict cz = b.at(ContactBatch::kCz);
  double* __restrict ratio = b.at(ContactBatch::kRatio);
#pragma GCC ivdep
  for (int e = 0; e < m; ++e) {
    const double dist = std::sqrt(dist2[e]);
    const double delta = cut[e] - dist;
    const Vec3 n = Vec3{dx[e], dy[e], dz[e]} / dist;  // from i to j
    const double sqrt_d = std::sqrt(delta);
    const Vec3 vr = Vec3{vx[e], vy[e], vz[e]} + cross(Vec3{wx[e], wy[e], wz[e]}, n);
    ContactCoefficients c;
    c.kn = kn[e], c.eta_n0 = eta_n0[e], c.kt0 = kt0[e], c.eta_t0 = eta_t0[e], c.mu = mu[e];
    double hist[3] = {sx[e], sy[e], sz[e]};
    const ContactForce cf =
        hertz_mindlin(c, slip, delta, sqrt_d, std::sqrt(sqrt_d), n, vr, dt, hist);
    const Vec3 couple = cross(n, cf.tangent);
    sx[e] = hist[0], sy[e] = hist[1], sz[e] = hist[2];
    fx[e] = cf.force.x, fy[e] = cf.force.y, fz[e] = cf.force.z;
    cx[e] = couple.x, cy[e] = couple.y, cz[e] = couple.z;
    ratio[e] = delta * inv_r_min[e];
  }
}

// Rows per sweep block: the block's pairs are computed (in batches) before its tablets are
// integrated; small enough that the block's tablets stay in L1.
constexpr int kBlock = 16;
// How far ahead of the sweep thread t fetches its boundary rows and cross-pair results once
// thread t + 1 has computed them (rows; results).
constexpr int kFetchAheadRows = 3 * kBlock, kFetchAheadResults = 96;
// How many cross pairs ahead of its computation thread t + 1 fetches the pair's owner row.
constexpr int kFetchAheadCross = 16;
// Rows of its own that thread t + 1 takes back for writing late in its cross-pair phase.
constexpr int kTakeBackRows = 2 * kBlock;

// Sweep modes: forces only (init), forces + second half kick (a call's last step), or also the
// next step's first half kick and drift (every other step).
enum class Sweep { kForces, kFinish, kFinishAndNext };

// What one thread saw during a step: its first failure, its largest overlap ratio, and the two
// largest squared displacements of its tablets since the last neighbour-list build.
struct alignas(kLinePairBytes) ThreadFlags {
  Failure failure;
  double max_overlap = 0;
  double far1_2 = 0, far2_2 = 0;
  double busy = 0;  // seconds spent on pairs and tablets since the last partition (not waiting)
  double build_busy = 0;  // seconds in the last build's per-row phases (not waiting)
};

// One thread's wall time per phase over the backend's life (DRUMSIM_DEM_PROFILE=1 prints it).
struct alignas(kLinePairBytes) PhaseTimes {
  double rebuild = 0, cross = 0, wait_cross = 0, sweep = 0, wait_step = 0;
};

inline double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class DemBackend final : public Backend {
 public:
  explicit DemBackend(const BackendOptions& options) : threads_(std::max(1, options.threads)) {}
  // DRUMSIM_DEM_PROFILE=1: each thread's wall time per phase, on stderr, when the backend ends.
  ~DemBackend() override {
    const char* env = std::getenv("DRUMSIM_DEM_PROFILE");
    if (!env || std::string_view(env) != "1") return;
    for (std::size_t t = 0; t < times_.size(); ++t) {
      const PhaseTimes& p = times_[t];
      std::fprintf(stderr,
                   "dem profile: thread %zu: rebuild %.3f s, cross pairs %.3f s, waiting %.3f s, "
                   "sweep %.3f s, waiting at the step's end %.3f s\n",
                   t, p.rebuild, p.cross, p.wait_cross, p.sweep, p.wait_step);
    }
    std::fprintf(stderr, "dem profile: %lld neighbour-list builds, %d listed pairs\n",
                 static_cast<long long>(neighbors_.builds()), neighbors_.pair_count());
  }
  std::string_view name() const override { return "dem"; }

  void init(const Model& model, const State& state) override {
    const int n = model.n;
    m_ = model;
    w_ = state;
    order_.resize(n);
    for (int i = 0; i < n; ++i) order_[i] = i;
    force_.assign(3 * n, 0.0);
    torque_.assign(3 * n, 0.0);
    n_walls_ = model.wall_count();
    wall_history_.assign(static_cast<std::size_t>(3) * n * n_walls_, 0.0);
    skin_ = 0.5 * model.r_max;
    neighbors_ = dem::NeighborList();
    max_overlap_ = 0;
    wall_coeff_.resize(n);
    same_tablets_ = alike(model);
    size_scratch();
    barrier_.reset(1);
    rebuild(0, 1);
    evaluate_initial_forces();
  }

  // Pairs in the caller's numbering (i < j, i's side), sorted; walls per caller's tablet.
  ContactHistory contact_history() const override {
    ContactHistory h;
    const int n = m_.n;
    const std::size_t row = 3 * static_cast<std::size_t>(n_walls_);
    h.walls = n_walls_;
    h.wall_springs.resize(wall_history_.size());
    for (int a = 0; a < n; ++a)
      std::copy_n(&wall_history_[row * a], row, &h.wall_springs[row * order_[a]]);
    for (int a = 0; a < n; ++a)
      for (int k = neighbors_.pair_begin(a); k < neighbors_.pair_end(a); ++k) {
        const double* s = neighbors_.history(k);
        if (s[0] == 0 && s[1] == 0 && s[2] == 0) continue;  // open (or not yet loaded)
        const int i = order_[a], j = order_[neighbors_.partner(k)];
        const double sign = i < j ? 1.0 : -1.0;  // s_ji = -s_ij
        h.pairs.push_back(
            {std::min(i, j), std::max(i, j), {sign * s[0], sign * s[1], sign * s[2]}});
      }
    std::sort(h.pairs.begin(), h.pairs.end(), pair_before);
    return h;
  }

  // Every listed pair takes its spring from h (zero when h has none: the contact is open), every
  // tablet its wall springs; then the initial forces again, with them.
  void set_contact_history(const ContactHistory& h) override {
    if (h.empty()) return;
    const int n = m_.n;
    const std::size_t row = 3 * static_cast<std::size_t>(n_walls_);
    if (h.walls != n_walls_ || h.wall_springs.size() != row * n)
      throw InputError("contact history: " + std::to_string(h.wall_springs.size() / 3) +
                       " wall springs for " + std::to_string(h.walls) + " walls, the scene has " +
                       std::to_string(n) + " tablets and " + std::to_string(n_walls_) + " walls");
    std::vector<ContactHistory::Pair> sorted;  // (contact_history() gives them sorted)
    if (!std::is_sorted(h.pairs.begin(), h.pairs.end(), pair_before)) {
      sorted = h.pairs;
      std::sort(sorted.begin(), sorted.end(), pair_before);
    }
    const std::vector<ContactHistory::Pair>& pairs = sorted.empty() ? h.pairs : sorted;
    for (const auto& p : pairs)
      if (p.i < 0 || p.i >= p.j || p.j >= n)
        throw InputError("contact history: pair (" + std::to_string(p.i) + ", " +
                         std::to_string(p.j) + ") is not two of the " + std::to_string(n) +
                         " tablets in increasing order");
    for (int a = 0; a < n; ++a)
      std::copy_n(&h.wall_springs[row * order_[a]], row, &wall_history_[row * a]);
    for (int a = 0; a < n; ++a)
      for (int k = neighbors_.pair_begin(a); k < neighbors_.pair_end(a); ++k) {
        const int i = order_[a], j = order_[neighbors_.partner(k)];
        ContactHistory::Pair key;
        key.i = std::min(i, j);
        key.j = std::max(i, j);
        const auto it = std::lower_bound(pairs.begin(), pairs.end(), key, pair_before);
        const bool found = it != pairs.end() && it->i == key.i && it->j == key.j;
        const double sign = i < j ? 1.0 : -1.0;
        for (int c = 0; c < 3; ++c) neighbors_.history(k)[c] = found ? sign * it->spring[c] : 0.0;
      }
    for (std::size_t c = 0; c < cross_.size(); ++c)
      for (int a = 0; a < 3; ++a) cross_hist_[3 * c + a] = neighbors_.history(cross_[c])[a];
    std::fill(force_.begin(), force_.end(), 0.0);
    std::fill(torque_.begin(), torque_.end(), 0.0);
    evaluate_initial_forces();
  }

  // The caller's state in, n_steps on the backend's own (spatially sorted) copy, and back out.
  void step(const Model& model, State& s, int n_steps) override {
    (void)model;  // m_ is the model in the backend's tablet order
    copy_in(s);
    Failure failure;
    advance(m_, w_, n_steps, failure);
    copy_out(s);
    if (failure.kind) throw RunError(describe(failure, m_, w_));
  }

  // Per step: thread t > 0 computes the cross pairs thread t - 1 owns and flags them ready; then
  // every thread sweeps (pairs, walls, second half kick, stability check, and unless it is the
  // call's last step the next step's first half kick and drift), waiting for cross pairs only
  // where it needs them; one barrier ends the step. A neighbour-list rebuild (when the two
  // largest displacements add up to more than the skin) adds eight. Each thread keeps its first
  // failure, largest overlap and largest displacements in its own cache line, and publishes its
  // two largest displacements and "failed" tagged with the step
  // (signals_: a thread already in the next step must not change what a slower one reads for
  // this one); all read them alike after the barrier, so all take the same branch.
  void advance(const Model& model, State& s, int n_steps, Failure& failure) {
    if (n_steps <= 0) return;
#pragma omp parallel num_threads(threads_)
    {
#pragma omp single
      {
        barrier_.reset(omp_get_num_threads());
        flags_.assign(omp_get_num_threads(), ThreadFlags{});
        if (ready_threads_ != omp_get_num_threads()) {
          ready_threads_ = omp_get_num_threads();
          ready_.reset(ready_threads_);
        }
        for (int t = 0; t < omp_get_num_threads(); ++t)
          barrier_.payload(t).failed_at.store(INT64_MAX, std::memory_order_relaxed);
        if (static_cast<int>(times_.size()) < omp_get_num_threads())
          times_.resize(omp_get_num_threads());
        if (static_cast<int>(part_.size()) != omp_get_num_threads() + 1)
          partition(omp_get_num_threads());
      }  // implicit barrier
      const int tid = omp_get_thread_num(), threads = omp_get_num_threads();
      ThreadFlags& mine = flags_[tid];
      const std::int64_t step0 = s.step;  // s.step itself is thread 0's to update (at the end)
      for (int i = part_[tid]; i < part_[tid + 1]; ++i) {  // the first half kick and drift
        const Kick k = half_kick(model, i, Vec3::load(&force_[3 * i]), Vec3::load(&torque_[3 * i]));
        drift(model, s, i, step0, s.velocity(i) + k.dv, Vec3::load(&s.omega[3 * i]) + k.dw, mine);
      }
      publish(tid, epoch_ + 1);
      barrier_.wait(tid);
      int taken = 0;  // steps begun (the clock advances after the loop)
      for (int it = 0; it < n_steps; ++it) {
        const std::int64_t token = epoch_ + it + 1;
        taken = it + 1;
        // The two largest displacements of all tablets: the same values at any split, so the
        // same decision at any thread count.
        double far1_2 = 0, far2_2 = 0;
        for (int u = 0; u < threads; ++u) {
          const StepSignals& signals = barrier_.payload(u);
          const int slot = static_cast<int>(token & 1);
          if (signals.far_at[slot].load(std::memory_order_relaxed) != token) continue;
          for (const auto* far : {&signals.far1_2[slot], &signals.far2_2[slot]})
            dem::NeighborList::keep_largest(far->load(std::memory_order_relaxed), far1_2, far2_2);
        }
        const bool moved = neighbors_.needs_rebuild(far1_2, far2_2);
        const double t_start = seconds_now();
        if (moved) {
          barrier_.wait(tid);  // everyone has read the signals
          rebuild(tid, threads);
        }
        const double t0 = seconds_now();
        if (tid > 0) {  // the cross pairs thread tid - 1 owns; then tell it (and later threads)
          // The owner's export is for this step unless a build renumbered the rows since.
          const bool exported =
              !moved && barrier_.payload(tid - 1).export_at.load(std::memory_order_relaxed) == token;
          cross_pairs(model, s, tid, cross_begin_[tid - 1], cross_begin_[tid], exported, mine);
          ready_.signal(tid - 1, token);
        }
        const double t1 = seconds_now();
        const double waited =
            sweep(model, s, tid, it + 1 == n_steps ? Sweep::kFinish : Sweep::kFinishAndNext,
                  token, step0 + it + 1, mine);
        publish(tid, token + 1);
        const double t3 = seconds_now();
        mine.busy += (t3 - t0) - waited;
        barrier_.wait(tid);
        PhaseTimes& times = times_[tid];
        times.rebuild += t0 - t_start;
        times.cross += t1 - t0;
        times.wait_cross += waited;
        times.sweep += t3 - t1 - waited;
        times.wait_step += seconds_now() - t3;
        bool any_failure = false;
        for (int u = 0; u < threads; ++u)
          any_failure =
              any_failure || barrier_.payload(u).failed_at.load(std::memory_order_relaxed) <= token;
        if (any_failure) break;  // every thread sees the same signals after the barrier
      }
      // The clock, step by step as ever (the same sums), but not during the steps: time and
      // step share a cache line with the state's array pointers, which every thread reads.
      if (tid == 0) {
        for (int it = 0; it < taken; ++it) {
          s.time += model.dt;
          ++s.step;
          s.drum_angle += model.omega * model.dt;
        }
      }
    }
    epoch_ += n_steps + 1;
    store_cross_springs(0, static_cast<int>(cross_.size()));  // the list is whole between calls
    for (const ThreadFlags& t : flags_) {
      max_overlap_ = std::max(max_overlap_, t.max_overlap);
      if (t.failure.kind && t.failure.key < failure.key) failure = t.failure;
    }
  }

  // The first step's half kick needs the forces of the initial state, with the springs as they
  // are: evaluated at dt = 0 (the contact law integrates the slip over dt, and at m_.dt every
  // spring of a touching contact started a step ahead; 2026-12-16 review). force_ and torque_
  // are zero on entry.
  void evaluate_initial_forces() {
    Model now = m_;
    now.dt = 0;
    ThreadFlags flags;
    sweep(now, w_, 0, Sweep::kForces, 0, w_.step, flags);
  }

  // Cross pairs [c0, c1)'s springs back into the neighbour list (before a build or a checkpoint).
  void store_cross_springs(int c0, int c1) {
    for (int c = c0; c < c1; ++c)
      for (int a = 0; a < 3; ++a) neighbors_.history(cross_[c])[a] = cross_hist_[3 * c + a];
  }

  // Thread t's signals for the step with token `next`: its two largest displacements (then
  // cleared) and, once, the step it first failed in. Read by all after the next barrier; in
  // slots by step parity, tagged by step, so that a thread already in the next step cannot
  // change what a slower one reads for this one.
  void publish(int t, std::int64_t next) {
    ThreadFlags& f = flags_[t];
    StepSignals& signals = barrier_.payload(t);
    signals.far1_2[next & 1].store(f.far1_2, std::memory_order_relaxed);
    signals.far2_2[next & 1].store(f.far2_2, std::memory_order_relaxed);
    signals.far_at[next & 1].store(next, std::memory_order_relaxed);
    f.far1_2 = f.far2_2 = 0;
    if (f.failure.kind && signals.failed_at.load(std::memory_order_relaxed) == INT64_MAX)
      signals.failed_at.store(next - 1, std::memory_order_relaxed);
  }

  double max_overlap_ratio() const override { return max_overlap_; }

  bool can_checkpoint() const override { return true; }
  void save(BlobWriter& w) const override {
    w.put(max_overlap_);
    w.put_vector(order_);
    w.put_vector(w_.quat);
    w.put_vector(force_);
    w.put_vector(torque_);
    w.put_vector(wall_history_);
    neighbors_.save(w);
  }
  void load(const Model& model, BlobReader& r) override {
    max_overlap_ = r.get<double>();
    r.get_vector(order_);
    PageVector<double> quat;
    r.get_vector(quat);
    r.get_vector(force_);
    r.get_vector(torque_);
    r.get_vector(wall_history_);
    neighbors_.load(r);
    const std::size_t n = static_cast<std::size_t>(model.n);
    std::vector<char> seen(n, 0);
    bool permutation = order_.size() == n;
    for (std::size_t k = 0; permutation && k < n; ++k) {
      const int c = order_[k];
      permutation = c >= 0 && static_cast<std::size_t>(c) < n && !seen[c];
      if (permutation) seen[c] = 1;
    }
    if (!permutation || quat.size() != 4 * n || force_.size() != 3 * n ||
        wall_history_.size() != 3 * n * n_walls_ || neighbors_.pair_count() < 0)
      throw InputError("checkpoint: DEM state does not match the scene");
    // The model in the saved tablet order; the state follows at the next step's copy_in.
    m_ = model;
    for (std::size_t k = 0; k < n; ++k) {
      const int c = order_[k];
      m_.radius[k] = model.radius[c];
      m_.mass[k] = model.mass[c];
      m_.inv_mass[k] = model.inv_mass[c];
      m_.inv_inertia[k] = model.inv_inertia[c];
    }
    w_.resize(model.n);
    w_.quat.swap(quat);
    wall_coeff_.resize(n);
    same_tablets_ = alike(model);
    update_wall_coefficients(0, model.n);
    size_scratch();
    grow_pair_buffers();
    set_pair_coefficients(m_, 0, neighbors_.pair_count());
    partition(1);
  }

 private:
  // A neighbour-list build, preceded by spatial sorting: the tablets are renumbered in cell order
  // (everything per tablet moves with them: state, model properties, forces, wall springs), and
  // the list is built in the new numbering, carrying the pair springs over. Called by every
  // thread of the step's team (tid of threads), or by one with threads = 1.
  void rebuild(int tid, int threads) {
    const int n = m_.n;
    if (tid > 0) store_cross_springs(cross_begin_[tid - 1], cross_begin_[tid]);
    if (tid == 0) neighbors_.cell_order(n, w_.pos.data(), m_.r_max, skin_, new_order_);
    barrier_.wait(tid);
    // Each thread moves, searches and fills the rows it will most likely own after this build:
    // its rows of the last split (tablets move little between builds), so they start out in its
    // core's cache. An equal split when there is none.
    const auto [first, last] = build_rows(tid, threads);
    double busy_from = seconds_now(), busy = 0;
    const auto arrays = per_tablet_arrays();
    for (std::size_t a = 0; a < arrays.size(); ++a)
      permute_rows(*arrays[a].values, arrays[a].width, scratch_double_[a], first, last);
    permute_rows(w_.id, 1, scratch_int_[0], first, last);
    permute_rows(order_, 1, scratch_int_[1], first, last);
    busy += seconds_now() - busy_from;
    barrier_.wait(tid);
    if (tid == 0) {
      for (std::size_t a = 0; a < arrays.size(); ++a) arrays[a].values->swap(scratch_double_[a]);
      w_.id.swap(scratch_int_[0]);
      order_.swap(scratch_int_[1]);
      neighbors_.build_begin(n, w_.pos.data(), m_.r_max, skin_, threads, true);
    }
    barrier_.wait(tid);
    busy_from = seconds_now();
    update_wall_coefficients(first, last);  // read only after the last barrier below
    neighbors_.build_search(tid, first, last, w_.pos.data(), m_.radius.data());
    busy += seconds_now() - busy_from;
    barrier_.wait(tid);
    if (tid == 0) {
      neighbors_.build_assemble(n);
      grow_pair_buffers();
    }
    barrier_.wait(tid);
    busy_from = seconds_now();
    neighbors_.build_fill(tid, first, last, new_order_.data());
    neighbors_.build_finish(first, last, w_.pos.data());
    busy += seconds_now() - busy_from;
    if (tid < static_cast<int>(flags_.size())) flags_[tid].build_busy = busy;
    barrier_.wait(tid);
    const auto [pair_first, pair_last] = chunk(neighbors_.pair_count(), tid, threads);
    set_pair_coefficients(m_, pair_first, pair_last);
    // After thread 0's coefficients: with alike tablets the one record is thread 0's, and the
    // batches copy it.
    if (tid == 0) {
      plan_build_split(threads);
      partition(threads);
    }
    barrier_.wait(tid);
  }

  // Thread tid's rows in a build: its share of the build split (plan_build_split) or else of
  // the last sweep split, when that split is for this many threads; else chunk(). Read by all
  // threads before thread 0 changes them (the build's barriers order them).
  std::pair<int, int> build_rows(int tid, int threads) const {
    for (const std::vector<int>* split : {&build_part_, &part_})
      if (splits_rows(*split, threads)) return {(*split)[tid], (*split)[tid + 1]};
    return chunk(m_.n, tid, threads);
  }
  // Whether `split` divides the current tablets between `threads` threads.
  bool splits_rows(const std::vector<int>& split, int threads) const {
    return static_cast<int>(split.size()) == threads + 1 && split.back() == m_.n;
  }

  // The rows each thread moves, searches and fills at the next build (called by thread 0 at the
  // end of a build). Close to the sweep's split, so the rows start out in the thread's cache, but
  // balanced for the build's own work: the sweep split gives thread t + 1 fewer rows for the
  // cross pairs it computes, and with it thread 1 waited 9-20k TSC cycles per build after the
  // search (2026-12-16; 3-8k with this split). Shares follow the speed each thread showed in
  // this build (work over busy time), smoothed like the sweep's.
  void plan_build_split(int threads) {
    if (threads < 2) {
      build_part_.clear();
      return;
    }
    // A row's build work: its stencil scan (~10 pairs' worth) and its pairs.
    auto work_before = [&](int i) { return 10.0 * i + (i > 0 ? neighbors_.pair_end(i - 1) : 0); };
    if (static_cast<int>(build_share_.size()) != threads)
      build_share_.assign(threads, 1.0 / threads);
    if (splits_rows(build_part_, threads))  // this build ran on it (build_rows' first choice)
      update_shares(build_share_, build_part_, work_before,
                    [&](int r) { return flags_[r].build_busy; });
    split_by_share(build_share_, work_before, build_part_);
  }

  // share[r] <- half its old value, half thread r's measured speed (work of rows [part[r],
  // part[r + 1]) over its busy time) relative to the others'; clamped and normalised.
  template <class WorkBefore, class Busy>
  void update_shares(std::vector<double>& share, const std::vector<int>& part,
                     WorkBefore work_before, Busy busy) {
    const int threads = static_cast<int>(share.size());
    std::vector<double>& speed = scratch_speed_;
    speed.assign(threads, 0.0);
    double sum = 0;
    for (int r = 0; r < threads; ++r) {
      const double work = work_before(part[r + 1]) - work_before(part[r]);
      if (!(busy(r) > 0 && work > 0)) return;  // not measured: keep the shares
      speed[r] = work / busy(r);
      sum += speed[r];
    }
    for (int r = 0; r < threads; ++r)
      share[r] = std::clamp(0.5 * share[r] + 0.5 * speed[r] / sum, 0.1 / threads, 1.0);
    double total_share = 0;
    for (double x : share) total_share += x;
    for (double& x : share) x /= total_share;
  }

  // part = the split of rows [0, n) where thread t starts at the first row whose work up to and
  // including it reaches the shares of threads 0..t-1 (binary search: work_before ascends).
  template <class WorkBefore>
  void split_by_share(const std::vector<double>& share, WorkBefore work_before,
                      std::vector<int>& part) const {
    const int n = m_.n, threads = static_cast<int>(share.size());
    part.assign(threads + 1, n);
    part[0] = 0;
    const double total = work_before(n);
    double bound = 0;
    for (int t = 1; t < threads; ++t) {
      bound += total * share[t - 1];
      // The smallest i >= the last thread's row with work_before(i + 1) >= bound (or n): a row
      // heavier than a share leaves the thread before it empty, as a scan would.
      int lo = std::max(0, part[t - 1] - 1), hi = n;
      while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        if (work_before(mid + 1) >= bound) {
          hi = mid;
        } else {
          lo = mid + 1;
        }
      }
      part[t] = std::min(n, lo + 1);
    }
  }

  // Rows [first, last) of v (n x width) reordered into out: row k is old row new_order_[k].
  // out must have v's size (sized once in init).
  template <class T>
  void permute_rows(const PageVector<T>& v, int width, PageVector<T>& out, int first,
                    int last) const {
    for (int k = first; k < last; ++k) {
      const std::size_t from = static_cast<std::size_t>(new_order_[k]) * width;
      const std::size_t to = static_cast<std::size_t>(k) * width;
      for (int d = 0; d < width; ++d) out[to + d] = v[from + d];
    }
  }
  // Every per-tablet array of doubles that moves with its tablet at a renumbering (besides the
  // ints w_.id and order_), with its row width.
  struct TabletArray {
    PageVector<double>* values;
    int width;
  };
  std::array<TabletArray, kTabletArrays> per_tablet_arrays() {
    return {{{&w_.pos, 3}, {&w_.vel, 3}, {&w_.omega, 3}, {&w_.quat, 4}, {&force_, 3},
             {&torque_, 3}, {&wall_history_, 3 * n_walls_}, {&m_.radius, 1}, {&m_.mass, 1},
             {&m_.inv_mass, 1}, {&m_.inv_inertia, 1}}};
  }
  // The permutation's target buffers, one per permuted array, sized like them.
  void size_scratch() {
    const auto arrays = per_tablet_arrays();
    for (std::size_t a = 0; a < arrays.size(); ++a)
      scratch_double_[a].resize(arrays[a].values->size());
    scratch_int_[0].resize(w_.id.size());
    scratch_int_[1].resize(order_.size());
  }

  static bool alike(const Model& model) {
    for (int i = 1; i < model.n; ++i)
      if (model.radius[i] != model.radius[0] || model.mass[i] != model.mass[0]) return false;
    return true;
  }

  void update_wall_coefficients(int first, int last) {
    for (int i = first; i < last; ++i) {
      wall_coeff_[i] = contact_coefficients(m_.tablet_wall, m_.tangential_damping, m_.radius[i],
                                            m_.mass[i]);
      wall_coeff_[i].inv_r_min = 1.0 / m_.radius[i];
    }
  }

  // The caller's state into the backend's order, and back. Orientations are the backend's own
  // (renormalised only every 16th step, see rotate_quaternion); the caller gets unit copies.
  void copy_in(const State& s) {
    for (int k = 0; k < m_.n; ++k) {
      const int c = order_[k];
      w_.id[k] = s.id[c];
      for (int d = 0; d < 3; ++d) {
        w_.pos[3 * k + d] = s.pos[3 * c + d];
        w_.vel[3 * k + d] = s.vel[3 * c + d];
        w_.omega[3 * k + d] = s.omega[3 * c + d];
      }
    }
    w_.time = s.time;
    w_.step = s.step;
    w_.drum_angle = s.drum_angle;
  }
  void copy_out(State& s) const {
    for (int k = 0; k < m_.n; ++k) {
      const int c = order_[k];
      for (int d = 0; d < 3; ++d) {
        s.pos[3 * c + d] = w_.pos[3 * k + d];
        s.vel[3 * c + d] = w_.vel[3 * k + d];
        s.omega[3 * c + d] = w_.omega[3 * k + d];
      }
      const double* q = &w_.quat[4 * k];
      const double inv = 1.0 / std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (int d = 0; d < 4; ++d) s.quat[4 * c + d] = q[d] * inv;
    }
    s.time = w_.time;
    s.step = w_.step;
    s.drum_angle = w_.drum_angle;
  }

  // After a neighbour-list build: grow the pair coefficients (with headroom, so steady runs stop
  // allocating); set_pair_coefficients fills in pairs [first, last).
  // When all tablets are alike (same radius and mass) every pair has the same coefficients: one
  // record serves them all (pair_coeff(k)), which keeps ~50 bytes per pair out of the cache.
  void grow_pair_buffers() {
    const std::size_t pairs =
        same_tablets_ ? 1 : static_cast<std::size_t>(neighbors_.pair_count());
    if (pair_coeff_.size() < pairs) pair_coeff_.resize(pairs + pairs / 4);
  }
  void set_pair_coefficients(const Model& model, int first, int last) {
    if (same_tablets_) {
      if (first == 0 && model.n > 0) set_pair_coefficient(model, 0, 0, 0);
      return;
    }
    for (int k = first; k < last; ++k)
      set_pair_coefficient(model, k, neighbors_.first_of(k), neighbors_.partner(k));
  }
  const ContactCoefficients& pair_coeff(int k) const { return pair_coeff_[same_tablets_ ? 0 : k]; }
  void set_pair_coefficient(const Model& model, int k, int i, int j) {
    const double ri = model.radius[i], rj = model.radius[j];
    const double mi = model.mass[i], mj = model.mass[j];
    pair_coeff_[k] = contact_coefficients(model.tablet_tablet, model.tangential_damping,
                                          ri * rj / (ri + rj), mi * mj / (mi + mj));
    pair_coeff_[k].inv_r_min = 1.0 / std::min(ri, rj);
  }

  // Thread t's contiguous share of n items; ascending in t, so thread order is item order, which
  // makes "the first failure" the same at every thread count.
  static std::pair<int, int> chunk(int n, int t, int threads) {
    return dem::NeighborList::chunk(n, t, threads);
  }

  // Half a step's velocity and spin increments of force f and torque t on tablet i. Velocity
  // Verlet adds them twice per force evaluation (the step's second half kick and the next
  // step's first), so they are computed once and both kicks happen in registers: loading back
  // what was just stored element by element, in wider loads, stalls on store-to-load
  // forwarding (perf showed 5-7 % of the step on such loads).
  struct Kick {
    Vec3 dv, dw;
  };
  static Kick half_kick(const Model& model, int i, const Vec3& f, const Vec3& t) {
    const double half = 0.5 * model.dt;
    return {(f * model.inv_mass[i] + model.gravity) * half, t * half * model.inv_inertia[i]};
  }

  // Tablet i with velocity v and spin w after the next step's first half kick: stores them,
  // drifts and rotates it, and notes when it has moved far enough to need a rebuild. The
  // forces have then been used: force_ and torque_ are zeroed for the next step's sums.
  void drift(const Model& model, State& s, int i, std::int64_t step, const Vec3& v,
             const Vec3& w, ThreadFlags& flags) {
    v.store(&s.vel[3 * i]);
    w.store(&s.omega[3 * i]);
    Vec3{}.store(&force_[3 * i]);
    Vec3{}.store(&torque_[3 * i]);
    const Vec3 x = Vec3::load(&s.pos[3 * i]) + v * model.dt;
    x.store(&s.pos[3 * i]);
    const double ws[3] = {w.x, w.y, w.z}, xs[3] = {x.x, x.y, x.z};
    rotate_quaternion(&s.quat[4 * i], ws, model.dt, step % 16 == 0);
    dem::NeighborList::keep_largest(neighbors_.moved2(i, xs), flags.far1_2, flags.far2_2);
  }

  // The instability guard for tablet i with velocity v at the end of its step: excessive wall
  // overlap, a non-finite value, outside the drum.
  void guard(const Model& model, const State& s, int i, const Vec3& v, double wall_worst,
             ThreadFlags& flags) const {
    flags.max_overlap = std::max(flags.max_overlap, wall_worst);
    Failure fail;
    if (wall_worst > model.max_overlap) {
      fail = {1, i, -1, wall_worst};
    } else {
      const Vec3 x = s.position(i);
      const bool finite = std::isfinite(x.x + x.y + x.z + v.x + v.y + v.z);
      const DrumExit exit = drum_exit(model, x.x, x.y, x.z);
      if (finite && exit == DrumExit::kInside) return;
      fail = {!finite ? 2 : exit == DrumExit::kThroughWall ? 3 : 4, i, -1, 0};
    }
    fail.key = failure_key(i, -1);  // after all of i's pairs
    if (fail.key < flags.failure.key) flags.failure = fail;
  }

  // dq/dt = 1/2 (0, w) (x) q, first order. The step grows |q|^2 by 1 + (w dt/2)^2 (< 1e-4 for
  // 200 rad/s); normalising on every 16th step (by step number, so a resumed run does the same)
  // keeps |q| within 1e-3 of 1 and saves a square root and a division per tablet-step.
  // Orientation does not enter the forces of spheres; it is output for rendering.
  static void rotate_quaternion(double* q, const double* w, double dt, bool normalise) {
    const double h = 0.5 * dt;
    const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
    const double nw = qw + h * (-w[0] * qx - w[1] * qy - w[2] * qz);
    const double nx = qx + h * (w[0] * qw + w[1] * qz - w[2] * qy);
    const double ny = qy + h * (-w[0] * qz + w[1] * qw + w[2] * qx);
    const double nz = qz + h * (w[0] * qy - w[1] * qx + w[2] * qw);
    const double inv = normalise ? 1.0 / std::sqrt(nw * nw + nx * nx + ny * ny + nz * nz) : 1.0;
    q[0] = nw * inv; q[1] = nx * inv; q[2] = ny * inv; q[3] = nz * inv;
  }

  // Pair k = (i, j) into thread t's batch when the two touch (else its spring is zeroed and false
  // is returned); cross = its cross-pair slot, or -1. owner: i's row in the export buffer (a
  // cross pair whose owner exported it), else null: i's state is read in place.
  bool gather_pair(const Model& model, const State& s, int k, int i, int j, int cross,
                   ContactBatch& b, const double* owner = nullptr) {
    const Vec3 d = s.position(j) - (owner ? Vec3::load(owner) : s.position(i));
    // All tablets alike: the contact distance is the batch's constant (no radius loads).
    const double ri = b.uniform ? b.radius : model.radius[i];
    const double rj = b.uniform ? b.radius : model.radius[j];
    const double dist2 = dot(d, d), cut = b.uniform ? b.cut : ri + rj;
    double* hist = cross >= 0 ? &cross_hist_[3 * static_cast<std::size_t>(cross)]
                              : neighbors_.history(k);
    if (dist2 >= cut * cut) {
      hist[0] = hist[1] = hist[2] = 0;
      return false;
    }
    const int e = b.m++;
    b.pending[b.np++] = {k, i, j, e, cross};
    const Vec3 v = (owner ? Vec3::load(owner + 3) : s.velocity(i)) - s.velocity(j);
    const Vec3 w = Vec3::load(owner ? owner + 6 : &s.omega[3 * i]) * ri +
                   Vec3::load(&s.omega[3 * j]) * rj;
    const ContactCoefficients& c = pair_coeff(k);
    const double in[] = {d.x, d.y, d.z, dist2, v.x, v.y, v.z, w.x, w.y, w.z, hist[0], hist[1],
                         hist[2], cut, c.kn, c.eta_n0, c.kt0, c.eta_t0, c.mu, c.inv_r_min};
    static_assert(std::size(in) == ContactBatch::kFx, "the inputs come first, in Field order");
    if (b.uniform) {
      for (int f = 0; f < ContactBatch::kCut; ++f) b.ptr[f][e] = in[f];
    } else {
      for (int f = 0; f < ContactBatch::kFx; ++f) b.ptr[f][e] = in[f];
    }
    return true;
  }

  // Runs the batch; for each pending pair in order: its new spring, overlap check, and force and
  // couple (a cross pair's from its buffer), handed to use(pending, force, couple). Empties it.
  template <class Use>
  void flush(const Model& model, ContactBatch& b, ThreadFlags& flags, Use use) {
    contact_batch(b, model.dt, model.slip_direction);
    for (int p = 0; p < b.np; ++p) {
      const Pending& q = b.pending[p];
      const int e = q.slot;
      if (e < 0) {
        const double* out = &cross_result_[kCrossResult * static_cast<std::size_t>(q.cross)];
        use(q, Vec3::load(out), Vec3::load(out + 3));
        continue;
      }
      double* hist = q.cross >= 0 ? &cross_hist_[3 * static_cast<std::size_t>(q.cross)]
                                  : neighbors_.history(q.k);
      using F = ContactBatch::Field;
      const auto out = [&b, e](F f) { return b.ptr[f][e]; };
      hist[0] = out(F::kSx), hist[1] = out(F::kSy), hist[2] = out(F::kSz);
      const double ratio = out(F::kRatio);
      flags.max_overlap = std::max(flags.max_overlap, ratio);
      if (ratio > model.max_overlap) {
        const Failure f{1, q.i, q.j, ratio, failure_key(q.i, q.k)};
        if (f.key < flags.failure.key) flags.failure = f;
      }
      use(q, Vec3{out(F::kFx), out(F::kFy), out(F::kFz)},
          Vec3{out(F::kCx), out(F::kCy), out(F::kCz)});
    }
    b.m = b.np = 0;
  }

  // Cross pairs [c0, c1) into their buffer slots, by thread t (the next thread after their owner);
  // exported: the owner's rows are in export_ for this step (else they are read in place).
  void cross_pairs(const Model& model, const State& s, int t, int c0, int c1, bool exported,
                   ThreadFlags& flags) {
    ContactBatch& b = *batches_[t];
    auto owner_row = [&](int c) -> const double* {
      return exported ? &export_[export_row_[neighbors_.first_of(cross_[c])]] : nullptr;
    };
    // The owner's rows with cross pairs were written at the end of the last step: each pair's
    // owner row is fetched kFetchAheadCross pairs ahead, not the whole range at once (that also
    // pulled the rows in between, which have no cross pair, and stalled on the core's miss
    // buffers: cross pairs 0.047 -> 0.040 s per simulated second);
    auto fetch_owner = [&](int c) {
      if (const double* e = owner_row(c)) return prefetch_lines(e, e + kExportRow, false);
      const int i = neighbors_.first_of(cross_[c]);
      for (const PageVector<double>* a : {&s.pos, &s.vel, &s.omega})
        prefetch_lines(a->data() + 3 * i, a->data() + 3 * i + 3, false);
    };
    for (int c = c0; c < std::min(c1, c0 + kFetchAheadCross); ++c) fetch_owner(c);
    // and the flags it is about to write, which the owner read last step.
    prefetch_lines(cross_touching_.data() + c0, cross_touching_.data() + c1, true);
    // The touching ones' results packed in pair order from c0 (flush hands them over in order):
    // the thread that reads them gets a few dense cache lines, not one per pair; streamed, as the
    // export (the owner read them last step: a plain store would first take each line back).
    std::size_t result = c0;
    auto store = [this, &result](const Pending&, const Vec3& f, const Vec3& couple) {
      double* out = &cross_result_[kCrossResult * result++];
      const double values[kCrossResult] = {f.x, f.y, f.z, couple.x, couple.y, couple.z};
      for (int a = 0; a < kCrossResult; ++a) stream(out + a, values[a]);
    };
    // Late in this phase, this thread's own first rows are taken back (see take_back_first_rows).
    const int c_late = c0 + (c1 - c0) * 7 / 8;
    if (c0 == c1) take_back_first_rows(s, part_[t], part_[t + 1]);
    for (int c = c0; c < c1; ++c) {
      const int k = cross_[c];
      if (c == c_late) take_back_first_rows(s, part_[t], part_[t + 1]);
      if (c + kFetchAheadCross < c1) fetch_owner(c + kFetchAheadCross);
      cross_touching_[c] = gather_pair(model, s, k, neighbors_.first_of(k), neighbors_.partner(k),
                                       c, b, owner_row(c));
      if (b.full()) flush(model, b, flags, store);
    }
    flush(model, b, flags, store);
    fence_streams();  // before the ready flag
  }

  // Thread t's sweep over its tablets [part_[t], part_[t + 1]) (see the top of the file): the
  // cross pairs it is partner of; then block by block of kBlock rows: the rows' touching pairs
  // and own cross pairs in pair order, in batches through the vectorised kernel, each force added
  // to the owner and subtracted from the partner; then each tablet's walls and, per mode, its
  // integration. force_ and torque_ are zero on entry (drift zeroed them) and hold each
  // tablet's total on exit, unless the next step's drift followed (kFinishAndNext).
  // token: this step's (for the cross pairs' ready flags); step: the step number drift
  // integrates into. Returns the seconds spent waiting for cross pairs.
  double sweep(const Model& model, State& s, int t, Sweep mode, std::int64_t token,
               std::int64_t step, ThreadFlags& flags) {
    const int first = part_[t], last = part_[t + 1];
    double waited = 0;
    auto wait_for = [&](int owner) {
      if (ready_.ready(owner, token)) return;
      const double t0 = seconds_now();
      ready_.wait(owner, token);
      waited += seconds_now() - t0;
    };
    // The cross pairs of lower threads are the first terms of this thread's sums, and none of
    // this thread's tablets may move before they are computed (they read them).
    for (int u = 0; u < t; ++u) wait_for(u);
    for (int u = 0; u < t; ++u) {
      std::size_t result = cross_begin_[u];  // thread u's results are packed from here
      for (int c = cross_begin_[u]; c < cross_begin_[u + 1]; ++c) {
        if (!cross_touching_[c]) continue;
        const double* out = &cross_result_[kCrossResult * result++];
        const int j = neighbors_.partner(cross_[c]);
        if (j >= first && j < last)
          subtract_from_partner(model, j, Vec3::load(out), Vec3::load(out + 3));
      }
    }
    ContactBatch& b = *batches_[t];
    auto accumulate = [this, &model](const Pending& q, const Vec3& f, const Vec3& couple) {
      if (q.slot >= 0) subtract_from_partner(model, q.j, f, couple);
      double* fi = &force_[3 * q.i];
      double* ti = &torque_[3 * q.i];
      const double ri = model.radius[q.i];
      fi[0] += f.x; fi[1] += f.y; fi[2] += f.z;
      ti[0] += couple.x * ri; ti[1] += couple.y * ri; ti[2] += couple.z * ri;
    };
    int next_cross = cross_begin_[t], next_result = cross_begin_[t];
    bool own_cross_ready = cross_begin_[t] == cross_begin_[t + 1];
    // Thread t + 1 has written the results (and, on the step after a build, read the boundary
    // rows in place): they are fetched a window ahead of the sweep (rows for writing), not all at
    // once, so the few dozen lines in flight leave the core's miss buffers to the sweep's own
    // misses. Skipping the rows' fetch on the other steps gained nothing (2026-12-17).
    int fetched_row = last, fetched_result = cross_begin_[t];
    // The rows with cross pairs go to the export buffer as they drift (the next step reads them).
    const bool exporting = mode == Sweep::kFinishAndNext && cross_begin_[t] < cross_begin_[t + 1];
    const int results_end = cross_begin_[t + 1];
    for (int b0 = first; b0 < last; b0 += kBlock) {
      const int b1 = std::min(last, b0 + kBlock);
      if (!own_cross_ready && b1 > first_cross_row_[t]) {  // this block has the first of them
        wait_for(t);
        own_cross_ready = true;
        fetched_row = b0;
        prefetch_lines(cross_touching_.data() + cross_begin_[t],
                       cross_touching_.data() + cross_begin_[t + 1], false);
      }
      if (fetched_row < last) {
        const int to = std::min(last, b1 + kFetchAheadRows);
        prefetch_boundary(s, fetched_row, to, true);
        fetched_row = to;
      }
      if (own_cross_ready && fetched_result < results_end) {
        const int to = std::min(results_end, next_result + kFetchAheadResults);
        prefetch_lines(cross_result_.data() + kCrossResult * fetched_result,
                       cross_result_.data() + kCrossResult * to, false);
        fetched_result = std::max(fetched_result, to);
      }
      for (int i = b0; i < b1; ++i) {
        for (int k = neighbors_.pair_begin(i); k < neighbors_.pair_end(i); ++k) {
          const int j = neighbors_.partner(k);
          if (j >= last) {  // a cross pair, computed by thread t + 1
            const int c = next_cross++;
            if (cross_touching_[c]) b.pending[b.np++] = {k, i, j, -1, next_result++};
          } else {
            gather_pair(model, s, k, i, j, -1, b);
          }
          if (b.full()) flush(model, b, flags, accumulate);
        }
      }
      flush(model, b, flags, accumulate);
      for (int i = b0; i < b1; ++i) {
        Vec3 fi = Vec3::load(&force_[3 * i]), ti = Vec3::load(&torque_[3 * i]);
        double wall_worst = 0;
        add_walls(model, s, i, fi, ti, wall_worst);
        if (mode == Sweep::kForces) {
          fi.store(&force_[3 * i]);
          ti.store(&torque_[3 * i]);
          continue;
        }
        const Kick k = half_kick(model, i, fi, ti);  // the step's second half kick
        const Vec3 v = s.velocity(i) + k.dv, w = Vec3::load(&s.omega[3 * i]) + k.dw;
        guard(model, s, i, v, wall_worst, flags);
        if (mode == Sweep::kFinishAndNext) {  // and the next step's first, same forces
          drift(model, s, i, step, v + k.dv, w + k.dw, flags);
          if (exporting && export_row_[i] >= 0) export_tablet(s, i, &export_[export_row_[i]]);
        } else {  // the forces are kept for the next call's first half kick
          v.store(&s.vel[3 * i]);
          w.store(&s.omega[3 * i]);
          fi.store(&force_[3 * i]);
          ti.store(&torque_[3 * i]);
        }
      }
    }
    if (exporting) {
      fence_streams();  // before export_at and the barrier's release
      barrier_.payload(t).export_at.store(token + 1, std::memory_order_relaxed);
    }
    return waited;
  }
  static void export_tablet(const State& s, int i, double* out) {
    for (int a = 0; a < 3; ++a) {
      stream(out + a, s.pos[3 * i + a]);
      stream(out + 3 + a, s.vel[3 * i + a]);
      stream(out + 6 + a, s.omega[3 * i + a]);
    }
  }

  // Thread t + 1's first rows [first, first + kTakeBackRows), fetched for writing: thread t's
  // hardware prefetchers, following its writes through its last rows at the end of a step, run
  // on past them into the next thread's first rows (same pages) and take those lines. Measured
  // 2026-12-16 with per-line load timers at the start of thread 1's sweep: ~5 lines a step of
  // orientations, wall springs and pair springs were remote (350-450 TSC cycles each), and its
  // first two blocks took 429 and 347 cycles per row against ~260 in its interior; taken back
  // here, 270 and 232, and 2 threads +2-3 %. Not at the step's start (tried: no change), when
  // thread t's last prefetches may still be on their way; 16 rows too few, 64 no better.
  void take_back_first_rows(const State& s, int first, int last) const {
    const int end = std::min(last, first + kTakeBackRows);
    if (end <= first) return;
    for (const PageVector<double>* a : {&s.pos, &s.vel, &s.omega, &force_, &torque_})
      prefetch_lines(a->data() + 3 * first, a->data() + 3 * end, true);
    prefetch_lines(s.quat.data() + 4 * first, s.quat.data() + 4 * end, true);
    const std::size_t wall_row = 3 * static_cast<std::size_t>(n_walls_);
    prefetch_lines(wall_history_.data() + wall_row * first, wall_history_.data() + wall_row * end,
                   true);
    prefetch_lines(neighbors_.history(neighbors_.pair_begin(first)),
                   neighbors_.history(neighbors_.pair_begin(end)), true);
  }

  // Prefetches every cache line of [begin, end), for writing or for reading.
  template <class T>
  static void prefetch_lines(const T* begin, const T* end, bool write) {
    const auto* p = reinterpret_cast<const char*>(reinterpret_cast<std::uintptr_t>(begin) &
                                                  ~std::uintptr_t{63});
    const auto* e = reinterpret_cast<const char*>(end);
    if (write) {  // PREFETCHW (GCC emits a read prefetch for rw = 1 unless -mprfchw)
#if defined(__x86_64__)
      for (; p < e; p += 64) asm volatile("prefetchw %0" : : "m"(*p));
#else
      for (; p < e; p += 64) __builtin_prefetch(p, 1);
#endif
    } else {
      for (; p < e; p += 64) __builtin_prefetch(p, 0);
    }
  }
  // The lines of rows [first, last) that the next thread reads in place for the cross pairs on
  // the step after a build (the owner fetches its boundary rows for writing with it).
  static void prefetch_boundary(const State& s, int first, int last, bool write) {
    for (const PageVector<double>* a : {&s.pos, &s.vel, &s.omega})
      prefetch_lines(a->data() + 3 * first, a->data() + 3 * last, write);
  }

  // Newton's third law: -force on partner j, and the couple with the same sign, times R_j.
  void subtract_from_partner(const Model& model, int j, const Vec3& force, const Vec3& couple) {
    double* fj = &force_[3 * j];
    double* tj = &torque_[3 * j];
    const double rj = model.radius[j];
    fj[0] -= force.x; fj[1] -= force.y; fj[2] -= force.z;
    tj[0] += couple.x * rj; tj[1] += couple.y * rj; tj[2] += couple.z * rj;
  }

  // The split of the tablets between `threads` threads (part_) and the cross pairs it makes
  // (cross_, cross_begin_). Work is counted as 2 per tablet (walls, integration) + 1 per listed
  // pair, and each thread gets a share of it in proportion to the speed it showed since the last
  // split (work done / time busy, smoothed): on a shared machine one core may run slower than
  // the other, and a fixed half-half split would make the fast one wait at every barrier.
  // Results do not depend on the split.
  void partition(int threads) {
    const int n = m_.n;
    // Work of rows [0, i): 2 per tablet + 1 per listed pair (ascending in i).
    auto work_before = [&](int i) {
      return 2.0 * i + (i > 0 ? neighbors_.pair_end(i - 1) : 0);
    };
    if (static_cast<int>(share_.size()) != threads) {
      share_.assign(threads, 1.0 / threads);
    } else if (static_cast<int>(part_.size()) == threads + 1 &&
               static_cast<int>(flags_.size()) == threads) {
      update_shares(share_, part_, work_before, [&](int r) { return flags_[r].busy; });
    }
    for (ThreadFlags& f : flags_) f.busy = 0;
    split_by_share(share_, work_before, part_);
    // Cross pairs: partners ascend in each row, so a row's cross pairs are a suffix of it.
    cross_begin_.assign(threads + 1, 0);
    cross_.clear();
    for (int r = 0; r < threads; ++r) {
      cross_begin_[r] = static_cast<int>(cross_.size());
      for (int i = part_[r]; i < part_[r + 1]; ++i) {
        const int b = neighbors_.pair_begin(i), e = neighbors_.pair_end(i);
        if (b == e || neighbors_.partner(e - 1) < part_[r + 1]) continue;
        int k = e - 1;
        while (k > b && neighbors_.partner(k - 1) >= part_[r + 1]) --k;
        for (; k < e; ++k) cross_.push_back(k);
      }
    }
    cross_begin_[threads] = static_cast<int>(cross_.size());
    // Export rows: one per owner of cross pairs, in row order; each thread's from a line of its own.
    export_row_.assign(n, -1);
    std::size_t rows_end = 0;
    for (int r = 0; r < threads; ++r) {
      rows_end = (rows_end + 7) & ~std::size_t{7};
      for (int c = cross_begin_[r]; c < cross_begin_[r + 1]; ++c) {
        int& row = export_row_[neighbors_.first_of(cross_[c])];
        if (row < 0) {
          row = static_cast<int>(rows_end);
          rows_end += kExportRow;
        }
      }
    }
    if (export_.size() < rows_end) export_.resize(rows_end + rows_end / 4);
    first_cross_row_.assign(threads, n);
    for (int r = 0; r < threads; ++r)
      if (cross_begin_[r] < cross_begin_[r + 1])
        first_cross_row_[r] = neighbors_.first_of(cross_[cross_begin_[r]]);
    if (cross_touching_.size() < cross_.size()) {
      cross_touching_.resize(cross_.size() + cross_.size() / 4);
      cross_result_.resize(kCrossResult * cross_touching_.size());
    }
    // The cross pairs' springs move to a buffer of their own for the steps until the next build:
    // the thread that computes them is not the one whose rows hold them, and two threads writing
    // neighbouring springs would share cache lines.
    if (cross_hist_.size() < 3 * cross_.size())
      cross_hist_.resize(3 * (cross_.size() + cross_.size() / 4));
    for (std::size_t c = 0; c < cross_.size(); ++c)
      for (int a = 0; a < 3; ++a) cross_hist_[3 * c + a] = neighbors_.history(cross_[c])[a];
    while (static_cast<int>(batches_.size()) < threads)
      batches_.push_back(std::make_unique<ContactBatch>());
    for (auto& b : batches_)
      b->set_uniform(same_tablets_ && n > 0, n > 0 ? 2 * m_.radius[0] : 0, pair_coeff_[0]);
  }

  // One tablet against one wall: n points from the tablet into the wall, vw = wall velocity at
  // the contact point. Zeroes the wall history when not touching. Adds into f, t.
  void wall_contact(const Model& model, const State& s, int i, int slot, double delta,
                    const Vec3& n, const Vec3& vw, Vec3& f, Vec3& t, double& worst) {
    double* hist = &wall_history_[3 * (static_cast<std::size_t>(i) * n_walls_ + slot)];
    if (delta <= 0) {
      hist[0] = hist[1] = hist[2] = 0;
      return;
    }
    const double ri = model.radius[i];
    const Vec3 vr = s.velocity(i) - vw + cross(Vec3::load(&s.omega[3 * i]) * ri, n);
    const ContactForce c =
        hertz_mindlin(wall_coeff_[i], model.slip_direction, delta, n, vr, model.dt, hist);
    f += c.force;
    t += cross(n, c.tangent) * ri;
    worst = std::max(worst, delta * wall_coeff_[i].inv_r_min);
  }

  // Tablet i's walls (cylinder, end walls, planes), added into f and t; wall_worst = the largest
  // wall overlap ratio.
  void add_walls(const Model& model, const State& s, int i, Vec3& f, Vec3& t,
                 double& wall_worst) {
    const double omega_end = model.end_walls == EndWalls::kRotating ? model.omega : 0.0;
    const double ri = model.radius[i];
    const Vec3 x = s.position(i);
    if (model.drum_enabled) {
      // Most tablets are away from the mantle: test rho^2 against a bound a little inside the
      // contact distance first, and take the square root only near the wall (wall_contact
      // then decides with the exact overlap, so the result is the same as always taking it).
      const double rho2 = x.x * x.x + x.y * x.y;
      const double inner = model.drum_radius - ri;
      if (inner > 0 && rho2 < inner * inner * (1 - 1e-9)) {
        double* hist = &wall_history_[3 * (static_cast<std::size_t>(i) * n_walls_ + kCylinder)];
        hist[0] = hist[1] = hist[2] = 0;
      } else if (rho2 > 0) {
        const double rho = std::sqrt(rho2);
        const Vec3 nrm{x.x / rho, x.y / rho, 0.0};
        const Vec3 c = x + nrm * ri;  // contact point
        wall_contact(model, s, i, kCylinder, rho + ri - model.drum_radius, nrm,
                     Vec3{-model.omega * c.y, model.omega * c.x, 0.0}, f, t, wall_worst);
      }
      if (model.end_walls != EndWalls::kNone) {
        const double h = model.drum_half_length;
        wall_contact(model, s, i, kEndLow, ri - (x.z + h), Vec3{0, 0, -1},
                     Vec3{-omega_end * x.y, omega_end * x.x, 0.0}, f, t, wall_worst);
        wall_contact(model, s, i, kEndHigh, x.z + ri - h, Vec3{0, 0, 1},
                     Vec3{-omega_end * x.y, omega_end * x.x, 0.0}, f, t, wall_worst);
      }
    }
    for (std::size_t p = 0; p < model.planes.size(); ++p) {
      const PlaneDef& pl = model.planes[p];
      wall_contact(model, s, i, kFirstPlane + static_cast<int>(p),
                   ri - dot(x - pl.point, pl.normal), -pl.normal, Vec3{}, f, t, wall_worst);
    }
  }

  static std::string describe(const Failure& f, const Model& model, const State& s) {
    char buf[512];
    const double dt_hint = 0.5 * model.dt;
    const Vec3 x = s.position(f.i);
    if (f.kind == 4) return fell_out_message(model, s.id[f.i], s.time, x.z);
    if (f.kind == 1) {
      const std::string who = f.j >= 0 ? "tablets " + std::to_string(s.id[f.i]) + " and " +
                                             std::to_string(s.id[f.j])
                                       : "tablet " + std::to_string(s.id[f.i]) + " and a wall";
      std::snprintf(buf, sizeof buf,
                    "unstable at step %lld (t = %.6f s): %s overlap by %.3g %% of the radius "
                    "(limit contact.max_overlap = %.3g %%). Try simulation.dt = %.3g s; if "
                    "that fails alike, the overlap is the material's own (soft tablets at "
                    "speed), which no dt changes: raise contact.max_overlap or the Young's "
                    "modulus.",
                    static_cast<long long>(s.step), s.time, who.c_str(), 100 * f.value,
                    100 * model.max_overlap, dt_hint);
    } else {
      std::snprintf(buf, sizeof buf,
                    "unstable at step %lld (t = %.6f s): tablet %d %s (x = %.4g %.4g %.4g m). "
                    "Try simulation.dt = %.3g s.",
                    static_cast<long long>(s.step), s.time, s.id[f.i],
                    f.kind == 3 ? "left the drum" : "has a non-finite position or velocity", x.x,
                    x.y, x.z, dt_hint);
    }
    return buf;
  }

  int threads_ = 1;
  Model m_;                               // the model, per-tablet arrays in the backend's order
  State w_;                               // the state in the backend's order
  PageVector<int> order_;                 // the caller's index of the backend's tablet k (n)
  PageVector<int> new_order_;             // scratch: the next renumbering (new k -> old k)
  PageVector<double> scratch_double_[kTabletArrays];  // permutation targets (size_scratch)
  PageVector<int> scratch_int_[2];
  PageVector<double> force_, torque_;     // per tablet (n x 3)
  std::vector<PhaseTimes> times_;         // one per thread
  std::vector<ThreadFlags> flags_;        // one per thread (own line pair)
  dem::ReadyFlags ready_;                 // thread t's cross pairs are computed (by t + 1)
  int ready_threads_ = 0;
  struct StepSignals {                    // what a thread tells the others about a step
    std::atomic<std::int64_t> far_at[2] = {0, 0};      // by token parity: the step of far*_2
    std::atomic<double> far1_2[2] = {0.0, 0.0}, far2_2[2] = {0.0, 0.0};  // largest moves^2
    std::atomic<std::int64_t> failed_at{INT64_MAX};     // token of its first failing step
    std::atomic<std::int64_t> export_at{0};             // its export_ rows are for this step
  };
  dem::SpinBarrier<StepSignals> barrier_;  // signals travel with the arrival
  std::int64_t epoch_ = 0;                // step tokens: one per step, never reused
  std::vector<int> part_;                 // thread t sweeps tablets [part_[t], part_[t + 1])
  std::vector<double> share_;             // thread t's share of the work (sums to 1)
  std::vector<int> build_part_;           // thread t builds rows [build_part_[t], ...[t + 1])
  std::vector<double> build_share_;       // and its share of the build's work
  std::vector<double> scratch_speed_;
  PageVector<int> cross_;                 // cross pairs (pair indices, increasing), by thread
  // Tablet i's row in export_ (its position, velocity and spin as of its last drift, which its
  // thread streams there for the next thread's cross pairs), or -1: no cross pair. Read in place,
  // the boundary rows' lines went to the next core every step and had to be taken back before
  // the owner wrote them again, and the results made the same trip the other way. Streamed
  // (2026-12-17, vCPUs 446-540 ns apart, interleaved with the kernel before): thread 0's boundary
  // blocks 26.7-27.2k -> 23.4-25.1k TSC cycles a step; the bench's 2-thread figure, median of 12
  // rounds, 1.77 -> 1.82x the pinned mean (higher in 10 of 12); single 2-thread runs +0.5 to
  // +1.8 % (faster in 53 of 84); 1 thread unchanged.
  std::vector<int> export_row_;
  PageVector<double> export_;
  std::vector<int> first_cross_row_;      // thread t's first row with a cross pair (or n)
  std::vector<int> cross_begin_;          // thread t's own cross pairs start at cross_begin_[t]
  PageVector<double> cross_hist_;         // the cross pairs' springs between builds (3 each)
  PageVector<unsigned char> cross_touching_;  // per cross pair: touching in this step
  PageVector<double> cross_result_;       // the touching ones' results (kCrossResult each),
                                          // packed from cross_begin_[t] for thread t's
  std::vector<std::unique_ptr<ContactBatch>> batches_;  // per thread
  PageVector<ContactCoefficients> pair_coeff_;  // (pairs, or 1 when same_tablets_)
  bool same_tablets_ = false;             // all tablets have the same radius and mass
  PageVector<ContactCoefficients> wall_coeff_;  // tablet-wall, per tablet (n)
  PageVector<double> wall_history_;       // tangential spring per tablet and wall (n x walls x 3)
  int n_walls_ = 0;
  double skin_ = 0;
  dem::NeighborList neighbors_;
  double max_overlap_ = 0;
};

}  // namespace

std::unique_ptr<Backend> make_dem_backend(const BackendOptions& options) {
  return std::make_unique<DemBackend>(options);
}

}  // namespace drumsim
