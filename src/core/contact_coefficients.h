// Hertz-Mindlin contact coefficients, shared by the DEM kernel (backends/dem/contact_law.h) and
// the automatic time step's dashpot bound (core/timestep.cpp), so both use the same eta_n, eta_t.
#pragma once
#include <cmath>

#include "core/model.h"

namespace drumsim {

// The constant part of each coefficient for one pair of bodies; the overlap supplies the rest:
//   k_n d^{3/2} = kn * d * sqrt(d),        eta_n = eta_n0 * d^{1/4}
//   k_t = kt0 * sqrt(d),                   eta_t = eta_t0 * d^{1/4}
struct ContactCoefficients {
  double kn = 0;      // 4/3 E* sqrt(R*)
  double eta_n0 = 0;  // alpha* sqrt(m* kn)
  double kt0 = 0;     // 8 G* sqrt(R*)
  double eta_t0 = 0;  // Hertz-Mindlin: 2 sqrt(5/6) beta sqrt(m* kt0); Tsuji: eta_n0
  double mu = 0;
  double inv_r_min = 0;  // 1 / min(R_i, R_j) (1 / R_i for a wall): overlap ratio for the guard
};

inline ContactCoefficients contact_coefficients(const PairLaw& law, TangentialDamping damping,
                                                double r_star, double m_star) {
  ContactCoefficients c;
  const double sqrt_r = std::sqrt(r_star);
  c.kn = 4.0 / 3.0 * law.e_star * sqrt_r;
  c.eta_n0 = law.alpha_star * std::sqrt(m_star * c.kn);
  c.kt0 = 8.0 * law.g_star * sqrt_r;
  c.eta_t0 = damping == TangentialDamping::kTsuji
                 ? c.eta_n0
                 : 2.0 * std::sqrt(5.0 / 6.0) * law.beta_abs * std::sqrt(m_star * c.kt0);
  c.mu = law.mu;
  return c;
}

}  // namespace drumsim
