// The paper's DEM kernel.
//
// Integration: velocity Verlet in the LAMMPS/LIGGGHTS form (half kick, drift, forces, half
// kick): second order in positions, symplectic for conservative forces; the dashpot and the
// tangential spring see the half-step velocities. Orientations: q += dt/2 (0, w) q, normalised.
//
// Threads and determinism: one OpenMP region spans all steps of a call. Pair forces are computed
// per pair into a per-pair buffer (phase 1, parallel over pair owners), then each tablet gathers
// its pairs in a fixed order — first those it owns, then those where it is the partner, each in
// increasing pair index — and adds its walls (phase 2, parallel over tablets). No atomics, no
// reduction whose order depends on the thread count: 1 and N threads give bit-identical states.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "backends/dem/contact_law.h"
#include "backends/dem/dem_backend.h"
#include "backends/dem/neighbor_list.h"
#include "core/error.h"

namespace drumsim {
namespace {

using dem::ContactCoefficients;
using dem::ContactForce;
using dem::contact_coefficients;
using dem::hertz_mindlin;

// Wall slots per tablet: 0 = cylinder, 1 = end wall z = -L/2, 2 = end wall z = +L/2, 3.. planes.
constexpr int kCylinder = 0, kEndLow = 1, kEndHigh = 2, kFirstPlane = 3;

// What stopped a step (first failure in tablet order), reported after the parallel region.
struct Failure {
  int kind = 0;  // 0 none, 1 overlap, 2 non-finite, 3 left the drum
  int i = -1, j = -1;
  double value = 0;
};

class DemBackend final : public Backend {
 public:
  explicit DemBackend(const BackendOptions& options) : threads_(std::max(1, options.threads)) {}
  std::string_view name() const override { return "dem"; }

  void init(const Model& model, const State& state) override {
    const int n = model.n;
    force_.assign(3 * n, 0.0);
    torque_.assign(3 * n, 0.0);
    n_walls_ = model.wall_count();
    wall_history_.assign(static_cast<std::size_t>(3) * n * n_walls_, 0.0);
    overlap_.assign(n, 0.0);
    partner_of_worst_.assign(n, -1);
    skin_ = 0.3 * model.r_max;
    neighbors_ = dem::NeighborList();
    max_overlap_ = 0;
    wall_coeff_.resize(n);
    for (int i = 0; i < n; ++i)
      wall_coeff_[i] = contact_coefficients(model.tablet_wall, model.tangential_damping,
                                            model.radius[i], model.mass[i]);
    neighbors_.build(n, state.pos.data(), model.radius.data(), model.r_max, skin_);
    on_rebuild(model);
#pragma omp parallel num_threads(threads_)
    compute_forces(model, state);
  }

  void step(const Model& model, State& s, int n_steps) override {
    Failure failure;
#pragma omp parallel num_threads(threads_)
    for (int it = 0; it < n_steps; ++it) {
      kick_drift(model, s);
#pragma omp single
      {
        s.time += model.dt;
        ++s.step;
        s.drum_angle += model.omega * model.dt;
        if (neighbors_.needs_rebuild(model.n, s.pos.data())) {
          neighbors_.build(model.n, s.pos.data(), model.radius.data(), model.r_max, skin_);
          on_rebuild(model);
        }
      }  // implicit barrier
      compute_forces(model, s);
      kick(model, s);
#pragma omp single
      failure = check_stability(model, s);
      if (failure.kind) break;  // every thread sees the same value after the barrier
    }
    if (failure.kind) throw RunError(describe(failure, model, s));
  }

  double max_overlap_ratio() const override { return max_overlap_; }

  bool can_checkpoint() const override { return true; }
  void save(BlobWriter& w) const override {
    w.put(max_overlap_);
    w.put_vector(force_);
    w.put_vector(torque_);
    w.put_vector(wall_history_);
    neighbors_.save(w);
  }
  void load(const Model& model, BlobReader& r) override {
    max_overlap_ = r.get<double>();
    r.get_vector(force_);
    r.get_vector(torque_);
    r.get_vector(wall_history_);
    neighbors_.load(r);
    if (force_.size() != 3 * static_cast<std::size_t>(model.n) ||
        wall_history_.size() != 3 * static_cast<std::size_t>(model.n) * n_walls_)
      throw InputError("checkpoint: DEM state does not match the scene");
    on_rebuild(model);
  }

 private:
  // After a neighbour-list build: grow the pair buffers (with headroom, so steady runs stop
  // allocating) and fill in each pair's contact coefficients.
  void on_rebuild(const Model& model) {
    const std::size_t pairs = static_cast<std::size_t>(neighbors_.pair_count());
    if (pair_overlap_.size() < pairs) {
      const std::size_t cap = pairs + pairs / 4;
      pair_force_.resize(3 * cap);
      pair_couple_.resize(3 * cap);
      pair_overlap_.resize(cap);
      pair_coeff_.resize(cap);
    }
    for (std::size_t k = 0; k < pairs; ++k) {
      const int i = neighbors_.first_of(static_cast<int>(k));
      const int j = neighbors_.partner(static_cast<int>(k));
      const double ri = model.radius[i], rj = model.radius[j];
      const double mi = model.mass[i], mj = model.mass[j];
      pair_coeff_[k] = contact_coefficients(model.tablet_tablet, model.tangential_damping,
                                            ri * rj / (ri + rj), mi * mj / (mi + mj));
    }
  }

  // Half a step of the last forces and torques on tablet i's velocity and spin.
  void half_kick(const Model& model, State& s, int i) const {
    const double half = 0.5 * model.dt, im = model.inv_mass[i], ii = model.inv_inertia[i];
    const Vec3 g = model.gravity;
    double* v = &s.vel[3 * i];
    double* w = &s.omega[3 * i];
    v[0] += half * (force_[3 * i] * im + g.x);
    v[1] += half * (force_[3 * i + 1] * im + g.y);
    v[2] += half * (force_[3 * i + 2] * im + g.z);
    for (int d = 0; d < 3; ++d) w[d] += half * torque_[3 * i + d] * ii;
  }

  // First half kick and drift (inside the parallel region).
  void kick_drift(const Model& model, State& s) {
#pragma omp for schedule(static)
    for (int i = 0; i < model.n; ++i) {
      half_kick(model, s, i);
      double* x = &s.pos[3 * i];
      for (int d = 0; d < 3; ++d) x[d] += model.dt * s.vel[3 * i + d];
      rotate_quaternion(&s.quat[4 * i], &s.omega[3 * i], model.dt);
    }
  }

  // Second half kick.
  void kick(const Model& model, State& s) {
#pragma omp for schedule(static)
    for (int i = 0; i < model.n; ++i) half_kick(model, s, i);
  }

  static void rotate_quaternion(double* q, const double* w, double dt) {
    // dq/dt = 1/2 (0, w) (x) q
    const double h = 0.5 * dt;
    const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
    const double nw = qw + h * (-w[0] * qx - w[1] * qy - w[2] * qz);
    const double nx = qx + h * (w[0] * qw + w[1] * qz - w[2] * qy);
    const double ny = qy + h * (-w[0] * qz + w[1] * qw + w[2] * qx);
    const double nz = qz + h * (w[0] * qy - w[1] * qx + w[2] * qw);
    const double inv = 1.0 / std::sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
    q[0] = nw * inv; q[1] = nx * inv; q[2] = ny * inv; q[3] = nz * inv;
  }

  // Phase 1 for one pair k = (i, j): force on i and the couple n x F_t into the pair buffers.
  void pair_force(const Model& model, const State& s, int k) {
    const int i = neighbors_.first_of(k), j = neighbors_.partner(k);
    double* hist = neighbors_.history(k);
    double* f = &pair_force_[3 * k];
    double* c = &pair_couple_[3 * k];
    const double ri = model.radius[i], rj = model.radius[j];
    const Vec3 d = s.position(j) - s.position(i);
    const double dist2 = dot(d, d), cut = ri + rj;
    if (dist2 >= cut * cut) {
      hist[0] = hist[1] = hist[2] = 0;
      f[0] = f[1] = f[2] = c[0] = c[1] = c[2] = 0;
      pair_overlap_[k] = 0;
      return;
    }
    const double dist = std::sqrt(dist2);
    const double delta = cut - dist;
    const Vec3 n = d / dist;  // from i to j
    const Vec3 wi = Vec3::load(&s.omega[3 * i]), wj = Vec3::load(&s.omega[3 * j]);
    const Vec3 vr = s.velocity(i) - s.velocity(j) + cross(wi * ri + wj * rj, n);
    const ContactForce cf =
        hertz_mindlin(pair_coeff_[k], model.slip_direction, delta, n, vr, model.dt, hist);
    cf.force.store(f);
    cross(n, cf.tangent).store(c);
    pair_overlap_[k] = delta / std::min(ri, rj);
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
    worst = std::max(worst, delta / ri);
  }

  // Forces and torques for the current positions (inside the parallel region).
  void compute_forces(const Model& model, const State& s) {
    const int n = model.n;
    const int pairs = neighbors_.pair_count();
#pragma omp for schedule(static)
    for (int k = 0; k < pairs; ++k) pair_force(model, s, k);

    // Phase 2: gather pairs in a fixed order, then walls.
    const double omega_end = model.end_walls == EndWalls::kRotating ? model.omega : 0.0;
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      const double ri = model.radius[i];
      Vec3 f, t;
      double worst = 0;
      int worst_j = -1;
      for (int k = neighbors_.pair_begin(i); k < neighbors_.pair_end(i); ++k) {
        f += Vec3::load(&pair_force_[3 * k]);
        t += Vec3::load(&pair_couple_[3 * k]) * ri;
        if (pair_overlap_[k] > worst) { worst = pair_overlap_[k]; worst_j = neighbors_.partner(k); }
      }
      // As the partner: -F, and the couple R_j n x F_t with the same sign as the owner's.
      for (int r = neighbors_.reverse_begin(i); r < neighbors_.reverse_end(i); ++r) {
        const int k = neighbors_.reverse_pair(r);
        f -= Vec3::load(&pair_force_[3 * k]);
        t += Vec3::load(&pair_couple_[3 * k]) * ri;
        if (pair_overlap_[k] > worst) { worst = pair_overlap_[k]; worst_j = neighbors_.first_of(k); }
      }
      double wall_worst = 0;
      const Vec3 x = s.position(i);
      if (model.drum_enabled) {
        const double rho = std::sqrt(x.x * x.x + x.y * x.y);
        if (rho > 0) {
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
      if (wall_worst > worst) { worst = wall_worst; worst_j = -1; }
      f.store(&force_[3 * i]);
      t.store(&torque_[3 * i]);
      overlap_[i] = worst;
      partner_of_worst_[i] = worst_j;
    }
  }

  // Instability guard: excessive overlap, NaN, a tablet outside the drum. Serial, in tablet order.
  Failure check_stability(const Model& model, const State& s) {
    Failure fail;
    double step_max = 0;
    for (int i = 0; i < model.n; ++i) {
      const double o = overlap_[i];
      step_max = std::max(step_max, o);
      if (!fail.kind && o > model.max_overlap) fail = {1, i, partner_of_worst_[i], o};
      const Vec3 x = s.position(i), v = s.velocity(i);
      const bool finite = std::isfinite(x.x + x.y + x.z + v.x + v.y + v.z);
      bool outside = false;
      if (model.drum_enabled) {
        outside = x.x * x.x + x.y * x.y > model.drum_radius * model.drum_radius;
        if (model.end_walls != EndWalls::kNone)
          outside = outside || std::abs(x.z) > model.drum_half_length;
      }
      if (!fail.kind && (!finite || outside)) fail = {finite ? 3 : 2, i, -1, 0};
    }
    max_overlap_ = std::max(max_overlap_, step_max);
    return fail;
  }

  static std::string describe(const Failure& f, const Model& model, const State& s) {
    char buf[512];
    const double dt_hint = 0.5 * model.dt;
    const Vec3 x = s.position(f.i);
    if (f.kind == 1) {
      const std::string who = f.j >= 0 ? "tablets " + std::to_string(s.id[f.i]) + " and " +
                                             std::to_string(s.id[f.j])
                                       : "tablet " + std::to_string(s.id[f.i]) + " and a wall";
      std::snprintf(buf, sizeof buf,
                    "unstable at step %lld (t = %.6f s): %s overlap by %.0f %% of the radius "
                    "(limit contact.max_overlap = %.0f %%). Try simulation.dt = %.3g s.",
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
  std::vector<double> force_, torque_;    // per tablet (n x 3)
  std::vector<double> overlap_;           // worst overlap ratio of each tablet this step (n)
  std::vector<int> partner_of_worst_;     // its partner (-1 = a wall) (n)
  std::vector<double> pair_force_;        // force on the pair's owner (pairs x 3)
  std::vector<double> pair_couple_;       // n x F_t of the pair (pairs x 3)
  std::vector<double> pair_overlap_;      // overlap / min radius (pairs)
  std::vector<ContactCoefficients> pair_coeff_;  // (pairs)
  std::vector<ContactCoefficients> wall_coeff_;  // tablet-wall, per tablet (n)
  std::vector<double> wall_history_;      // tangential spring per tablet and wall (n x walls x 3)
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
