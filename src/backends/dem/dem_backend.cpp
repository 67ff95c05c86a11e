// Integration: velocity Verlet in the LAMMPS/LIGGGHTS form (half kick, drift, forces, half
// kick): second order in positions, symplectic for conservative forces; the dashpot and the
// tangential spring see the half-step velocities. Orientations: q += dt/2 (0, w) q, normalised.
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

using dem::ContactForce;
using dem::hertz_mindlin;

// Wall slots per tablet: 0 = cylinder, 1 = end wall z = -L/2, 2 = end wall z = +L/2, 3.. planes.
constexpr int kCylinder = 0, kEndLow = 1, kEndHigh = 2, kFirstPlane = 3;

class DemBackend final : public Backend {
 public:
  explicit DemBackend(const BackendOptions& options) : options_(options) {}
  std::string_view name() const override { return "dem"; }

  void init(const Model& model, const State& state) override {
    const int n = model.n;
    force_.assign(3 * n, 0.0);
    torque_.assign(3 * n, 0.0);
    n_walls_ = model.wall_count();
    wall_history_.assign(static_cast<std::size_t>(3) * n * n_walls_, 0.0);
    skin_ = 0.2 * model.r_max;
    neighbors_ = dem::NeighborList();
    max_overlap_ = 0;
    compute_forces(model, state);
  }

  void step(const Model& model, State& s, int n_steps) override {
    const int n = model.n;
    const double dt = model.dt, half = 0.5 * dt;
    const Vec3 g = model.gravity;
    for (int it = 0; it < n_steps; ++it) {
      // Half kick and drift.
      for (int i = 0; i < n; ++i) {
        const double im = model.inv_mass[i], ii = model.inv_inertia[i];
        double* v = &s.vel[3 * i];
        double* w = &s.omega[3 * i];
        double* x = &s.pos[3 * i];
        v[0] += half * (force_[3 * i] * im + g.x);
        v[1] += half * (force_[3 * i + 1] * im + g.y);
        v[2] += half * (force_[3 * i + 2] * im + g.z);
        for (int d = 0; d < 3; ++d) w[d] += half * torque_[3 * i + d] * ii;
        for (int d = 0; d < 3; ++d) x[d] += dt * v[d];
        rotate_quaternion(&s.quat[4 * i], w, dt);
      }
      s.time += dt;
      ++s.step;
      s.drum_angle += model.omega * dt;

      compute_forces(model, s);
      check_stability(model, s);

      // Second half kick.
      for (int i = 0; i < n; ++i) {
        const double im = model.inv_mass[i], ii = model.inv_inertia[i];
        double* v = &s.vel[3 * i];
        double* w = &s.omega[3 * i];
        v[0] += half * (force_[3 * i] * im + g.x);
        v[1] += half * (force_[3 * i + 1] * im + g.y);
        v[2] += half * (force_[3 * i + 2] * im + g.z);
        for (int d = 0; d < 3; ++d) w[d] += half * torque_[3 * i + d] * ii;
      }
    }
  }

  double max_overlap_ratio() const override { return max_overlap_; }

 private:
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

  void add_contact(int i, const ContactForce& c, const Vec3& n, double ri) {
    double* f = &force_[3 * i];
    f[0] += c.force.x; f[1] += c.force.y; f[2] += c.force.z;
    const Vec3 t = cross(n, c.tangent) * ri;
    double* tq = &torque_[3 * i];
    tq[0] += t.x; tq[1] += t.y; tq[2] += t.z;
  }

  // One tablet against one wall: n points from the tablet into the wall, vw = wall velocity at
  // the contact point. Zeroes the wall history when not touching.
  void wall_contact(const Model& model, const State& s, int i, int slot, double delta,
                    const Vec3& n, const Vec3& vw) {
    double* hist = &wall_history_[3 * (static_cast<std::size_t>(i) * n_walls_ + slot)];
    if (delta <= 0) {
      hist[0] = hist[1] = hist[2] = 0;
      return;
    }
    const double ri = model.radius[i];
    const Vec3 vr = s.velocity(i) - vw + cross(Vec3::load(&s.omega[3 * i]) * ri, n);
    const ContactForce c =
        hertz_mindlin(model.tablet_wall, model.tangential_damping, model.slip_direction, delta,
                      n, vr, ri, model.mass[i], model.dt, hist);
    add_contact(i, c, n, ri);
    note_overlap(delta / ri, i, -1, s);
  }

  void note_overlap(double ratio, int i, int j, const State& s) {
    if (ratio > step_overlap_) {
      step_overlap_ = ratio;
      worst_i_ = i;
      worst_j_ = j;
    }
    (void)s;
  }

  void compute_forces(const Model& model, const State& s) {
    const int n = model.n;
    std::fill(force_.begin(), force_.end(), 0.0);
    std::fill(torque_.begin(), torque_.end(), 0.0);
    step_overlap_ = 0;
    worst_i_ = worst_j_ = -1;

    if (neighbors_.needs_rebuild(n, s.pos.data()))
      neighbors_.build(n, s.pos.data(), model.radius.data(), model.r_max, skin_);

    // Tablet pairs (half list, i < j). n points from i to j.
    const PairLaw& law = model.tablet_tablet;
    for (int i = 0; i < n; ++i) {
      const Vec3 xi = s.position(i);
      const Vec3 vi = s.velocity(i);
      const Vec3 wi = Vec3::load(&s.omega[3 * i]);
      const double ri = model.radius[i];
      for (int k = neighbors_.pair_begin(i); k < neighbors_.pair_end(i); ++k) {
        const int j = neighbors_.partner(k);
        double* hist = neighbors_.history(k);
        const Vec3 d = s.position(j) - xi;
        const double rj = model.radius[j];
        const double dist2 = dot(d, d);
        const double cut = ri + rj;
        if (dist2 >= cut * cut) {
          hist[0] = hist[1] = hist[2] = 0;
          continue;
        }
        const double dist = std::sqrt(dist2);
        const double delta = cut - dist;
        const Vec3 nij = d / dist;
        const Vec3 wj = Vec3::load(&s.omega[3 * j]);
        const Vec3 vr = vi - s.velocity(j) + cross(wi * ri + wj * rj, nij);
        const double r_star = ri * rj / (ri + rj);
        const double m_star = model.mass[i] * model.mass[j] / (model.mass[i] + model.mass[j]);
        const ContactForce c = hertz_mindlin(law, model.tangential_damping,
                                             model.slip_direction, delta, nij, vr, r_star,
                                             m_star, model.dt, hist);
        add_contact(i, c, nij, ri);
        // Newton's third law: j gets -F; its torque R_j n x F_t has the same sign as i's.
        double* fj = &force_[3 * j];
        fj[0] -= c.force.x; fj[1] -= c.force.y; fj[2] -= c.force.z;
        const Vec3 tj = cross(nij, c.tangent) * rj;
        double* tqj = &torque_[3 * j];
        tqj[0] += tj.x; tqj[1] += tj.y; tqj[2] += tj.z;
        note_overlap(delta / std::min(ri, rj), i, j, s);
      }
    }

    // Walls: the rotating cylinder, the end walls, static planes.
    const double omega_end = model.end_walls == EndWalls::kRotating ? model.omega : 0.0;
    for (int i = 0; i < n; ++i) {
      const Vec3 x = s.position(i);
      const double ri = model.radius[i];
      if (model.drum_enabled) {
        const double rho = std::hypot(x.x, x.y);
        const double delta = rho + ri - model.drum_radius;
        if (rho > 0) {
          const Vec3 n{x.x / rho, x.y / rho, 0.0};
          const Vec3 c = x + n * ri;  // contact point
          wall_contact(model, s, i, kCylinder, delta, n,
                       Vec3{-model.omega * c.y, model.omega * c.x, 0.0});
        }
        if (model.end_walls != EndWalls::kNone) {
          const double h = model.drum_half_length;
          const Vec3 cl = x - Vec3{0, 0, ri}, ch = x + Vec3{0, 0, ri};
          wall_contact(model, s, i, kEndLow, ri - (x.z + h), Vec3{0, 0, -1},
                       Vec3{-omega_end * cl.y, omega_end * cl.x, 0.0});
          wall_contact(model, s, i, kEndHigh, x.z + ri - h, Vec3{0, 0, 1},
                       Vec3{-omega_end * ch.y, omega_end * ch.x, 0.0});
        }
      }
      for (std::size_t p = 0; p < model.planes.size(); ++p) {
        const PlaneDef& pl = model.planes[p];
        const double dist = dot(x - pl.point, pl.normal);
        wall_contact(model, s, i, kFirstPlane + static_cast<int>(p), ri - dist, -pl.normal,
                     Vec3{});
      }
    }
    max_overlap_ = std::max(max_overlap_, step_overlap_);
  }

  // Instability guard: NaN, excessive overlap, a tablet outside the drum.
  void check_stability(const Model& model, const State& s) const {
    char buf[512];
    const double dt_hint = 0.5 * model.dt;
    if (step_overlap_ > model.max_overlap) {
      const std::string who =
          worst_j_ >= 0 ? "tablets " + std::to_string(s.id[worst_i_]) + " and " +
                              std::to_string(s.id[worst_j_])
                        : "tablet " + std::to_string(s.id[worst_i_]) + " and a wall";
      std::snprintf(buf, sizeof buf,
                    "unstable at step %lld (t = %.6f s): %s overlap by %.0f %% of the radius "
                    "(limit contact.max_overlap = %.0f %%). Try simulation.dt = %.3g s.",
                    static_cast<long long>(s.step), s.time, who.c_str(), 100 * step_overlap_,
                    100 * model.max_overlap, dt_hint);
      throw RunError(buf);
    }
    for (int i = 0; i < model.n; ++i) {
      const Vec3 x = s.position(i);
      const Vec3 v = s.velocity(i);
      const bool finite = std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z) &&
                          std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
      bool outside = false;
      if (model.drum_enabled) {
        outside = std::hypot(x.x, x.y) > model.drum_radius;
        if (model.end_walls != EndWalls::kNone)
          outside = outside || std::abs(x.z) > model.drum_half_length;
      }
      if (!finite || outside) {
        std::snprintf(buf, sizeof buf,
                      "unstable at step %lld (t = %.6f s): tablet %d %s (x = %.4g %.4g %.4g m). "
                      "Try simulation.dt = %.3g s.",
                      static_cast<long long>(s.step), s.time, s.id[i],
                      finite ? "left the drum" : "has a non-finite position or velocity", x.x,
                      x.y, x.z, dt_hint);
        throw RunError(buf);
      }
    }
  }

  BackendOptions options_;
  std::vector<double> force_, torque_;  // (n x 3)
  std::vector<double> wall_history_;    // tangential spring per tablet and wall (n x walls x 3)
  int n_walls_ = 0;
  double skin_ = 0;
  dem::NeighborList neighbors_;
  double max_overlap_ = 0, step_overlap_ = 0;
  int worst_i_ = -1, worst_j_ = -1;
};

}  // namespace

std::unique_ptr<Backend> make_dem_backend(const BackendOptions& options) {
  return std::make_unique<DemBackend>(options);
}

}  // namespace drumsim
