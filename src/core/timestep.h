// Time-step criteria for Hertzian contacts (formula sheet: reference/contact-model.md).
#pragma once
#include <string>
#include <vector>

#include "core/scene.h"

namespace drumsim {

// Rayleigh time pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2(1+nu)).
double rayleigh_time(const MaterialDef& m, double radius);
// Hertz contact duration for an elastic impact at speed v: 2.868 (m*^2/(R* E*^2 v))^(1/5).
double hertz_contact_time(double m_star, double r_star, double e_star, double v);
// Hertz peak overlap for an elastic impact at speed v: (15 m* v^2 / (16 sqrt(R*) E*))^(2/5).
double hertz_peak_overlap(double m_star, double r_star, double e_star, double v);

struct TimeStepInfo {
  double dt = 0;              // the step in use [s]
  double rayleigh = 0;        // Rayleigh time of the smallest tablet [s]
  double contact_time = 0;    // shortest Hertz contact time at v_ref (tablet-tablet or wall) [s]
  double v_ref = 0;           // reference impact speed [m/s]
  double damping_rate = 0;    // largest dashpot rate (normal eta_n / m*, tangential
                              // eta_t / (2 m* / 7)) at v_ref's peak overlap [1/s]
  bool automatic = false;
  std::string describe() const;  // "dt = ... (dt/dt_R = ..., dt/t_c = ...)"
};

// Steps per Hertz contact the automatic choice aims at, and the fewest a user dt may give.
inline constexpr double kAutoStepsPerContact = 30.0;
inline constexpr double kMinStepsPerContact = 10.0;
inline constexpr double kAutoRayleighFraction = 0.2;
// The dashpots: the automatic dt keeps dt x damping_rate (the share of a contact's relative
// speed one step of damping removes, normal or tangential) at most kAutoDampingPerStep, a user
// dt at most kMaxDampingPerStep (explicit integration of a damper is stable below 2). Only low
// restitution reaches them: alpha* grows as e falls (e = 0.1: 2.8; 0.01: 10.7; 1e-4: 112), and
// e = 1e-4 failed at the contact-time step.
inline constexpr double kAutoDampingPerStep = 0.5;
inline constexpr double kMaxDampingPerStep = 1.0;

// The most steps a run (simulation.duration) or the settling (simulation.settle, up to
// kMaxSettleFactor times it) may take: ~25 hours of the default scene at 10 M particle-steps/s,
// and far below where step counts overflow. More means a time step or a duration off by orders
// of magnitude.
inline constexpr double kMaxSteps = 1e9;
// Throws InputError naming the scene file and `key` (whose value is `value` seconds) unless the
// `seconds` it makes the run simulate are at most kMaxSteps steps of ts.dt.
void check_step_count(const Scene& scene, const char* key, double value, double seconds,
                      const TimeStepInfo& ts);

// The reference impact speed: the fastest of free fall across the drum (or 0.5 m/s without a
// drum), the drum wall speed, and the fastest initial tablet speed.
double reference_impact_speed(const Scene& scene, double max_initial_speed);

// Resolves scene.simulation.dt ("auto" = 0) against the contact criteria. Throws InputError
// when a user dt resolves a contact in fewer than kMinStepsPerContact steps.
TimeStepInfo resolve_time_step(const Scene& scene, const std::vector<double>& radius,
                               double max_initial_speed);

}  // namespace drumsim
