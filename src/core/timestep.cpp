#include "core/timestep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/contact_coefficients.h"
#include "core/error.h"
#include "core/model.h"

namespace drumsim {

double rayleigh_time(const MaterialDef& m, double radius) {
  const double g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return std::numbers::pi * radius * std::sqrt(m.density / g) /
         (0.1631 * m.poisson_ratio + 0.8766);
}

double hertz_contact_time(double m_star, double r_star, double e_star, double v) {
  return 2.868 * std::pow(m_star * m_star / (r_star * e_star * e_star * v), 0.2);
}

double hertz_peak_overlap(double m_star, double r_star, double e_star, double v) {
  return std::pow(15.0 * m_star * v * v / (16.0 * std::sqrt(r_star) * e_star), 0.4);
}

std::string TimeStepInfo::describe() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "dt = %.3g s (%s): dt/dt_R = %.3f (Rayleigh %.3g s), dt/t_c = %.3f "
                "(Hertz contact %.3g s at %.2f m/s, %.0f steps per contact)",
                dt, automatic ? "auto" : "user", dt / rayleigh, rayleigh, dt / contact_time,
                contact_time, v_ref, contact_time / dt);
  std::string text = buf;
  if (dt * damping_rate > 0.5 * kAutoDampingPerStep) {  // the dashpot sets or nearly sets it
    std::snprintf(buf, sizeof buf, ", dashpots %.2g of the contact speed per step",
                  dt * damping_rate);
    text += buf;
  }
  return text;
}

double reference_impact_speed(const Scene& scene, double max_initial_speed) {
  const double g = norm(scene.world.gravity);
  double v = 0.5;
  if (scene.drum.enabled) {
    v = std::sqrt(2.0 * g * scene.drum.diameter);
    v = std::max(v, std::abs(scene.drum.rpm) * 2 * std::numbers::pi / 60.0 * 0.5 * scene.drum.diameter);
  }
  return std::max(v, 2.0 * max_initial_speed);
}

// Where `key` was given, or a given dt (a step count is as much the dt's as the duration's), or
// with dt "auto" what sets the contact time, when the command line changed one of those.
static std::string where(const Scene& scene, std::string_view key) {
  if (scene.simulation.dt > 0) return where_given(scene, {key, "simulation.dt"});
  return where_given(scene, {key, "material.tablet.youngs_modulus", "material.wall.youngs_modulus",
                             "material.tablet.density", "material.tablet.restitution",
                             "material.wall.restitution", "tablets.diameter", "tablets.initial",
                             "world.gravity", "drum.rpm", "drum.diameter"});
}

void check_step_count(const Scene& scene, const char* key, double value, double seconds,
                      const TimeStepInfo& ts) {
  const double steps = seconds / ts.dt;
  if (steps <= kMaxSteps) return;  // NaN (0 / 0 from an underflowed dt) is refused too
  char span[64] = "";
  if (seconds != value) std::snprintf(span, sizeof span, " (up to %g s)", seconds);
  char from[96] = "";
  if (ts.automatic)
    std::snprintf(from, sizeof from,
                  " (dt \"auto\": the Hertz contact time at %.3g m/s, the Rayleigh time or the "
                  "dashpots)",
                  ts.v_ref);
  // With tablets.initial, the sizes and speeds that set it are that file's.
  const std::string tablets = scene.tablets.initial.empty()
                                  ? std::string("the tablets' size")
                                  : "the tablets' sizes and speeds in tablets.initial (" +
                                        scene.tablets.initial + ")";
  const std::string causes = ts.automatic ? "what sets the contact time: " + tablets +
                                                ", material.*.youngs_modulus, the impact "
                                                "speed (world.gravity, drum.rpm) and a low "
                                                "material.*.restitution"
                                          : std::string("simulation.dt");
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "%s = %g s%s is %.3g steps of dt = %.3g s%s; the limit is %.0e steps. Check %s "
                "and ",
                key, value, span, steps, ts.dt, from, kMaxSteps, key);
  throw InputError(where(scene, key) + buf + causes + ".");
}

TimeStepInfo resolve_time_step(const Scene& scene, const std::vector<double>& radius,
                               double max_initial_speed) {
  TimeStepInfo info;
  const double r_min = radius.empty() ? 0.5 * scene.tablets.diameter
                                      : *std::min_element(radius.begin(), radius.end());
  info.rayleigh = rayleigh_time(scene.tablet_material, r_min);
  info.v_ref = reference_impact_speed(scene, max_initial_speed);

  // Shortest contact: smallest tablet against its twin and against the wall.
  const double rho = scene.tablet_material.density;
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r_min * r_min * r_min;
  const PairLaw tt = make_pair_law(scene.tablet_material, scene.tablet_material, 1, 0);
  const PairLaw tw = make_pair_law(scene.tablet_material, scene.wall_material, 1, 0);
  const double tc_pair = hertz_contact_time(0.5 * m, 0.5 * r_min, tt.e_star, info.v_ref);
  const double tc_wall = hertz_contact_time(m, r_min, tw.e_star, info.v_ref);
  info.contact_time = std::min(tc_pair, tc_wall);

  // A tablet resting on a wall under its own weight, Hertz: m g = 4/3 E* sqrt(R) d^(3/2). When
  // that overlap already passes the guard, no time step helps (density 1e12 ran into the guard
  // at step 1 and suggested a dt that failed too): the tablets are too heavy for their
  // stiffness. (The default scene: 2 % of the radius; a bed's bottom layer carries a few times
  // one tablet's weight.)
  const double g = std::sqrt(dot(scene.world.gravity, scene.world.gravity));
  const double rest = std::pow(3 * m * g / (4 * tw.e_star * std::sqrt(r_min)), 2.0 / 3.0) / r_min;
  if (rest > scene.contact.max_overlap) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "a tablet resting on the wall would overlap it by %.3g %% of its radius under "
                  "its own weight (limit contact.max_overlap = %.0f %%): the tablets are too "
                  "heavy for their stiffness (material.tablet.density, material.*.youngs_modulus, "
                  "world.gravity)",
                  100 * rest, 100 * scene.contact.max_overlap);
    throw InputError(where_given(scene, {"material.tablet.density",
                                         "material.tablet.youngs_modulus",
                                         "material.wall.youngs_modulus", "world.gravity"}) +
                     buf);
  }

  // The dashpots' rates at the peak overlap of an elastic impact at v_ref, for the scene's e and
  // calibration, from the kernel's own coefficients: normal eta_n / m*; tangential, on the
  // contact point's effective mass 2 m* / 7 (rolling included), eta_t / (2 m* / 7) (~3.2x the
  // normal rate for Hertz-Mindlin at nu = 0.3; 3.5x with Tsuji's eta_t = eta_n).
  const DampingCalibration cal = scene.contact.damping_calibration;
  const PairLaw tt_e = make_pair_law(scene.tablet_material, scene.tablet_material,
                                     scene.tablet_material.restitution, 0, cal);
  const PairLaw tw_e = make_pair_law(scene.tablet_material, scene.wall_material,
                                     scene.wall_material.restitution, 0, cal);
  auto rate = [&](const PairLaw& law, double m_star, double r_star) {
    const ContactCoefficients c =
        contact_coefficients(law, scene.contact.tangential_damping, r_star, m_star);
    const double quart = std::pow(hertz_peak_overlap(m_star, r_star, law.e_star, info.v_ref), 0.25);
    return std::max(c.eta_n0 * quart / m_star, c.eta_t0 * quart / (2 * m_star / 7));
  };
  info.damping_rate = std::max(rate(tt_e, 0.5 * m, 0.5 * r_min), rate(tw_e, m, r_min));
  const double dt_auto =
      std::min({kAutoRayleighFraction * info.rayleigh, info.contact_time / kAutoStepsPerContact,
                kAutoDampingPerStep / info.damping_rate});
  if (scene.simulation.dt <= 0) {
    info.automatic = true;
    info.dt = dt_auto;
  } else {
    info.dt = scene.simulation.dt;
    if (info.dt > info.contact_time / kMinStepsPerContact) {
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "simulation.dt = %g s cannot resolve a contact: a Hertz contact at %.2f m/s "
                    "lasts %.3g s, i.e. only %.1f steps (at least %.0f are needed). Use dt <= "
                    "%.3g s or dt = \"auto\" (%.3g s).",
                    info.dt, info.v_ref, info.contact_time, info.contact_time / info.dt,
                    kMinStepsPerContact, info.contact_time / kMinStepsPerContact, dt_auto);
      throw InputError(where(scene, "simulation.dt") + buf);
    }
    if (info.dt * info.damping_rate > kMaxDampingPerStep) {
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "simulation.dt = %g s is too long for the dashpots of this restitution: one "
                    "step would damp %.2g of a contact's relative speed (at most %.0f; the "
                    "integration turns unstable at 2). Use dt <= %.3g s or dt = \"auto\" "
                    "(%.3g s).",
                    info.dt, info.dt * info.damping_rate, kMaxDampingPerStep,
                    kMaxDampingPerStep / info.damping_rate, dt_auto);
      throw InputError(where_given(scene, {"simulation.dt", "material.tablet.restitution",
                                           "material.wall.restitution"}) +
                       buf);
    }
  }
  check_step_count(scene, "simulation.duration", scene.simulation.duration, scene.simulation.duration,
                   info);
  return info;
}

}  // namespace drumsim
