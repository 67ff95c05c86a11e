// Hertz-Mindlin contact with a Tsuji dashpot and Cundall-Strack tangential history.
//
// Yamane et al. (1995) eqs. 6-11 with the corrected forms of reference/contact-model.md:
//   F_n = -(k_n d^{3/2} + eta_n v_n) n,  k_n = 4/3 E* sqrt(R*),  eta_n = alpha* sqrt(m* k_n) d^{1/4}
//   (clamped at zero: no attraction);  alpha* from e with m*, so e is independent of speed.
//   F_t = -k_t s - eta_t v_s,  k_t = 8 G* sqrt(R* d)  (Mindlin), s = tangential spring (history),
//   Coulomb: |F_t| <= mu |F_n|; when exceeded the spring is truncated to k_t |s| = mu |F_n|.
// One pure function over one contact record; used for tablet pairs and tablet-wall contacts.
#pragma once
#include <cmath>

#include "core/contact_coefficients.h"
#include "core/model.h"
#include "core/vec3.h"

namespace drumsim::dem {

// a when c, else b, per component (a blend once vectorised).
inline Vec3 select(bool c, const Vec3& a, const Vec3& b) {
  return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
}

struct ContactForce {
  Vec3 force;     // total force on body i [N]
  Vec3 tangent;   // tangential part of force on i [N] (for torques)
};

// The per-pair constants (ContactCoefficients, contact_coefficients) live in
// core/contact_coefficients.h: the automatic time step reads the dashpots from them too.
using drumsim::ContactCoefficients;
using drumsim::contact_coefficients;

// n: unit normal from i towards j (or the wall); delta > 0: overlap, sqrt_d = delta^{1/2},
// quart_d = delta^{1/4}; vr: velocity of i's contact point relative to j's; hist: tangential
// spring (3), updated in place. (The powers are arguments so that a caller can compute them for
// many contacts at once: their square roots are a long dependency chain.)
inline ContactForce hertz_mindlin(const ContactCoefficients& k, SlipDirection slip, double delta,
                                  double sqrt_d, double quart_d, const Vec3& n, const Vec3& vr,
                                  double dt, double* hist) {
  const double vn = dot(vr, n);  // > 0 while approaching

  // Normal: Hertz spring + Tsuji dashpot, paper eq. 6.
  double fn = k.kn * delta * sqrt_d + k.eta_n0 * quart_d * vn;
  if (fn < 0) fn = 0;  // no attraction while separating fast

  // Tangential spring: project the stored displacement onto the current tangent plane, then
  // integrate the slip velocity (paper eq. 8, sign corrected).
  const Vec3 vs = vr - n * vn;
  Vec3 s = Vec3::load(hist);
  s -= n * dot(s, n);
  s += vs * dt;

  const double kt = k.kt0 * sqrt_d;
  const double eta_t = k.eta_t0 * quart_d;
  Vec3 ft = -(s * kt) - vs * eta_t;

  // Coulomb limit, paper eq. 9-11: slide along the spring (continuous) or the slip velocity.
  // Written without branches (both outcomes computed, one selected) so that a loop over many
  // contacts vectorises; the selected outcome is rounded exactly as the branchy form would.
  const double ft_max = k.mu * fn;
  const double ft_mag2 = dot(ft, ft);
  const bool slide = ft_mag2 > ft_max * ft_max;
  const Vec3 slip_dir = select(slip == SlipDirection::kVelocity, vs, s);
  const double slip_mag2 = dot(slip_dir, slip_dir);
  const bool no_dir = slip_mag2 == 0;  // then slide against the force itself
  const Vec3 dir = select(no_dir, -ft, slip_dir);
  const Vec3 t = dir / std::sqrt(no_dir ? ft_mag2 : slip_mag2);
  s = select(slide, t * (ft_max / kt), s);
  ft = select(slide, t * -ft_max, ft);
  s.store(hist);
  return {n * -fn + ft, ft};
}

inline ContactForce hertz_mindlin(const ContactCoefficients& k, SlipDirection slip, double delta,
                                  const Vec3& n, const Vec3& vr, double dt, double* hist) {
  const double sqrt_d = std::sqrt(delta);
  return hertz_mindlin(k, slip, delta, sqrt_d, std::sqrt(sqrt_d), n, vr, dt, hist);
}

}  // namespace drumsim::dem
