#include "core/model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/blob.h"

namespace drumsim {

double tsuji_restitution(double a) {
  // RK4 on (xi, u = xi'); d tau small against the dimensionless contact time (~3.2).
  auto accel = [a](double xi, double u) {
    if (xi <= 0) return 0.0;
    const double f = xi * std::sqrt(xi) + a * std::sqrt(std::sqrt(xi)) * u;
    return f > 0 ? -f : 0.0;
  };
  const double h = 1e-3;
  double xi = 0, u = 1;
  for (int k = 0; k < 1000000; ++k) {
    const double k1x = u, k1u = accel(xi, u);
    const double k2x = u + 0.5 * h * k1u, k2u = accel(xi + 0.5 * h * k1x, u + 0.5 * h * k1u);
    const double k3x = u + 0.5 * h * k2u, k3u = accel(xi + 0.5 * h * k2x, u + 0.5 * h * k2u);
    const double k4x = u + h * k3u, k4u = accel(xi + h * k3x, u + h * k3u);
    xi += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
    if (xi <= 0 && k > 0) return -u;
  }
  return 0;  // never separates (not reached for a >= 0)
}

double tsuji_alpha_for_restitution(double e) {
  if (e >= 1) return 0;
  double lo = 0, hi = 1;
  while (tsuji_restitution(hi) > e) hi *= 2;
  for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_restitution(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double closed_form_alpha(double e) {
  const double ln_e = std::log(e);
  return std::sqrt(5.0) * -ln_e / std::sqrt(ln_e * ln_e + std::numbers::pi * std::numbers::pi);
}

PairLaw make_pair_law(const MaterialDef& a, const MaterialDef& b, double restitution,
                      double friction, DampingCalibration calibration) {
  PairLaw law;
  // 1/E* = (1-nu_a^2)/E_a + (1-nu_b^2)/E_b
  law.e_star = 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                      (1 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  // 1/G* = 2(2-nu_a)(1+nu_a)/E_a + 2(2-nu_b)(1+nu_b)/E_b
  law.g_star = 1.0 / (2 * (2 - a.poisson_ratio) * (1 + a.poisson_ratio) / a.youngs_modulus +
                      2 * (2 - b.poisson_ratio) * (1 + b.poisson_ratio) / b.youngs_modulus);
  // Dashpot from e with m*: e is then independent of impact speed (Antypov & Elliott 2011).
  law.alpha_star = calibration == DampingCalibration::kExact
                       ? tsuji_alpha_for_restitution(restitution)
                       : closed_form_alpha(restitution);
  law.beta_abs = law.alpha_star / std::sqrt(5.0);
  law.mu = friction;
  law.restitution = restitution;
  return law;
}

void State::resize(int count) {
  n = count;
  id.assign(count, 0);
  pos.assign(3 * count, 0.0);
  vel.assign(3 * count, 0.0);
  omega.assign(3 * count, 0.0);
  quat.assign(4 * count, 0.0);
  for (int i = 0; i < count; ++i) quat[4 * i] = 1.0;
}

Model compile_model(const Scene& scene, std::span<const double> radius, double dt) {
  Model m;
  m.n = static_cast<int>(radius.size());
  m.radius.assign(radius.begin(), radius.end());
  m.mass.resize(m.n);
  m.inv_mass.resize(m.n);
  m.inv_inertia.resize(m.n);
  const double rho = scene.tablet_material.density;
  for (int i = 0; i < m.n; ++i) {
    const double r = radius[i];
    m.mass[i] = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    m.inv_mass[i] = 1.0 / m.mass[i];
    m.inv_inertia[i] = 1.0 / (0.4 * m.mass[i] * r * r);
  }
  if (m.n > 0) {
    m.r_min = *std::min_element(radius.begin(), radius.end());
    m.r_max = *std::max_element(radius.begin(), radius.end());
  }
  // Tablet-tablet uses the tablet material's e and mu; tablet-wall the wall table's.
  m.tablet_tablet = make_pair_law(scene.tablet_material, scene.tablet_material,
                                  scene.tablet_material.restitution,
                                  scene.tablet_material.friction,
                                  scene.contact.damping_calibration);
  m.tablet_wall = make_pair_law(scene.tablet_material, scene.wall_material,
                                scene.wall_material.restitution, scene.wall_material.friction,
                                scene.contact.damping_calibration);
  m.tangential_damping = scene.contact.tangential_damping;
  m.slip_direction = scene.contact.slip_direction;
  m.max_overlap = scene.contact.max_overlap;
  m.gravity = scene.world.gravity;
  m.drum_enabled = scene.drum.enabled;
  m.drum_radius = 0.5 * scene.drum.diameter;
  m.drum_half_length = 0.5 * scene.drum.length;
  m.omega = scene.drum.rpm * 2.0 * std::numbers::pi / 60.0;
  m.end_walls = scene.drum.end_walls;
  m.planes = scene.planes;
  m.dt = dt;
  return m;
}

State make_state(const TabletSet& t) {
  State s;
  s.resize(t.size());
  s.id.assign(t.id.begin(), t.id.end());
  s.pos.assign(t.pos.begin(), t.pos.end());
  s.vel.assign(t.vel.begin(), t.vel.end());
  s.omega.assign(t.omega.begin(), t.omega.end());
  return s;
}

std::string fell_out_message(const Model& m, int id, double t, double z) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "tablet %d fell out of the drum's open end at t = %.6f s (z = %.4g m, the drum "
                "ends at +-%.4g m): drum.end_walls = \"none\" leaves both ends open; use "
                "\"rotating\" or \"stationary\" end walls",
                id, t, z, m.drum_half_length);
  return buf;
}

std::uint64_t state_hash(const State& s) {
  auto bytes = [](const auto& v) { return reinterpret_cast<const std::uint8_t*>(v.data()); };
  std::uint64_t h = fnv1a(reinterpret_cast<const std::uint8_t*>(&s.step), sizeof s.step);
  h = fnv1a(bytes(s.id), s.id.size() * sizeof(int), h);
  for (const PageVector<double>* v : {&s.pos, &s.vel, &s.omega, &s.quat})
    h = fnv1a(bytes(*v), v->size() * sizeof(double), h);
  return h;
}

std::int64_t tablets_for_fill(const Scene& scene) {
  const double r = 0.5 * scene.tablets.diameter;
  const double v_tablet = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double rd = 0.5 * scene.drum.diameter;
  const double v_drum = std::numbers::pi * rd * rd * scene.drum.length;
  // (64 bits: a 10 m drum of 4 mm tablets holds ~4e9, which overflowed an int into "no tablets")
  return std::llround(scene.tablets.fill * v_drum * scene.tablets.packing_fraction / v_tablet);
}

}  // namespace drumsim
