#include "io/scene_schema.h"

#include <cstdio>

namespace drumsim {

std::string Range::describe() const {
  char buf[128];
  const bool has_lo = lo > -1e307, has_hi = hi < 1e307;
  if (has_lo && has_hi)
    std::snprintf(buf, sizeof buf, "%s%g, %g%s", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
  else if (has_lo)
    std::snprintf(buf, sizeof buf, "%s %g", lo_open ? ">" : ">=", lo);
  else if (has_hi)
    std::snprintf(buf, sizeof buf, "%s %g", hi_open ? "<" : "<=", hi);
  else
    std::snprintf(buf, sizeof buf, "any");
  return buf;
}

namespace {

template <typename E>
int& as_int(E& e) {
  static_assert(sizeof(E) == sizeof(int));
  return reinterpret_cast<int&>(e);
}

void visit_material(SchemaVisitor& v, MaterialDef& m) {
  v.number("density", m.density, Range::positive(), "kg/m^3", "Solid density.");
  v.number("youngs_modulus", m.youngs_modulus, Range::positive(), "Pa", "Young's modulus E.");
  v.number("poisson_ratio", m.poisson_ratio, {-1, 0.5, true, true}, "-", "Poisson ratio nu.");
  v.number("restitution", m.restitution, {0, 1, true, false}, "-",
           "Normal coefficient of restitution e in (0, 1]. For [material.wall]: e of "
           "tablet-wall impacts.");
  v.number("friction", m.friction, Range::non_negative(), "-",
           "Coulomb sliding friction mu. For [material.wall]: mu of tablet-wall contacts.");
}

void visit_plane(SchemaVisitor& v, Scene& s, std::size_t k) {
  PlaneDef& p = s.planes[k];
  v.vec3("point", p.point, "m", "A point on the plane.");
  v.vec3("normal", p.normal, "-",
         "Normal pointing to the side where tablets are (normalised); required, non-zero.");
}

}  // namespace

void visit_scene(SchemaVisitor& v, Scene& s) {
  v.begin_table("simulation", "Run length, time step and seed.");
  v.number("duration", s.simulation.duration, Range::positive(), "s",
           "Drum rotation time after settling (the paper's T0 = 10 s); the analysis window.");
  v.number("settle", s.simulation.settle, Range::non_negative(), "s",
           "Minimum settling time under gravity before rotation; settling continues until the "
           "bed is at rest (fastest tablet < 5 mm/s), for at most max(10x this time, 0.5 s).");
  v.number_or_auto("dt", s.simulation.dt, Range::positive(), "s",
                   "Time step, or \"auto\" = min(0.2 Rayleigh time, Hertz contact time / 30, "
                   "0.5 / the dashpots' rate, which binds only below e ~ 0.2).");
  v.seed("seed", s.simulation.seed, "Seed of the random fill (non-negative integer).");
  v.end_table();

  v.begin_table("world", "Body forces.");
  v.vec3("gravity", s.world.gravity, "m/s^2", "Gravity vector.");
  v.end_table();

  v.begin_table("drum", "The drum: a cylinder about the z axis, centred at the origin.");
  v.boolean("enabled", s.drum.enabled, "false removes the drum (tests: planes only).");
  v.number("diameter", s.drum.diameter, Range::positive(), "m", "Inner diameter.");
  v.number("length", s.drum.length, Range::positive(), "m",
           "Axial length; the drum spans z in [-L/2, L/2].");
  v.number("rpm", s.drum.rpm, Range::between(-1e4, 1e4), "rev/min", "Rotation speed about +z.");
  v.choice("end_walls", as_int(s.drum.end_walls), {"rotating", "stationary", "none"},
           "Flat end walls at z = +-L/2: turning with the drum, fixed, or absent (an open "
           "drum: a tablet whose centre passes an end stops the run, exit 1; the random fill "
           "reaches the ends, so \"none\" needs tablets.initial).");
  v.end_table();

  v.begin_table("material", "Materials.");
  v.begin_table("tablet", "Tablet material; its e and mu govern tablet-tablet contacts.");
  visit_material(v, s.tablet_material);
  v.end_table();
  v.begin_table("wall", "Drum and plane material; its e and mu govern tablet-wall contacts.");
  visit_material(v, s.wall_material);
  v.end_table();
  v.end_table();

  v.begin_table("tablets", "The tablets (spheres).");
  v.number("diameter", s.tablets.diameter, Range::positive(), "m", "Mean diameter.");
  v.number("diameter_std", s.tablets.diameter_std, Range::non_negative(), "m",
           "Standard deviation of a normal size distribution, truncated at +-2 sigma; at most "
           "0.25 x tablets.diameter; 0 = one size. Sizes no lattice of the random fill holds "
           "are placed by their own sizes (docs/dem.md).");
  const bool from_csv = !s.tablets.initial.empty();
  v.set_active(!from_csv && s.tablets.count > 0);
  v.integer("count", s.tablets.count, Range::between(0, 5e6),
            "Number of tablets; 0 = derive from fill. Exclusive with fill.");
  v.set_active(!from_csv && s.tablets.count == 0);
  v.number("fill", s.tablets.fill, {0, 0.6, true, false}, "-",
           "Bulk bed volume / drum volume in (0, 0.6]; N = fill V_drum phi / V_tablet. The "
           "random fill holds 0.6 of one size in the default drum; a size spread holds less "
           "(its lattice is spaced by the largest tablet).");
  v.number("packing_fraction", s.tablets.packing_fraction, {0, 0.74, true, false}, "-",
           "Solid fraction phi of the bulk bed used to turn fill into a count.");
  v.set_active(true);
  v.text("initial", s.tablets.initial,
         "CSV with header id,x,y,z,vx,vy,vz,wx,wy,wz,r replacing the random fill and settling "
         "(relative paths are relative to the scene file; given with --set, to the working "
         "directory).");
  v.text("initial_contacts", s.tablets.initial_contacts,
         "CSV with header kind,id,other,sx,sy,sz: the tangential springs of those tablets' "
         "contacts, as a run writes them beside initial.csv (initial_contacts.csv); needs "
         "initial; paths as for initial. Without it every spring starts at zero.");
  v.end_table();

  v.table_array(
      "planes", "Extra static planes (any number).", s,
      [](const Scene& sc) { return sc.planes.size(); },
      [](Scene& sc, std::size_t n) { sc.planes.resize(n); }, visit_plane);

  v.begin_table("contact", "Contact-model options.");
  v.choice("tangential_damping", as_int(s.contact.tangential_damping), {"hertz-mindlin", "tsuji"},
           "hertz-mindlin: eta_t = 2 sqrt(5/6) beta sqrt(m* k_t) (LIGGGHTS/EDEM); tsuji: "
           "eta_t = eta_n (Tsuji et al. 1992).");
  v.choice("slip_direction", as_int(s.contact.slip_direction), {"spring", "velocity"},
           "Direction of the sliding force: along the tangential spring (continuous, "
           "LIGGGHTS) or along the slip velocity (the paper's eq. 11).");
  v.choice("damping_calibration", as_int(s.contact.damping_calibration),
           {"exact", "closed-form"},
           "exact: alpha* solved from the dimensionless Hertz-Tsuji impact so the measured e equals "
           "the target; closed-form: alpha* = sqrt(5)(-ln e)/sqrt(pi^2 + ln^2 e) as in LIGGGHTS "
           "(e = 0.3 then comes out as 0.40).");
  v.number("max_overlap", s.contact.max_overlap, {0, 1, true, false}, "-",
           "Instability guard: an overlap above this fraction of the smaller radius stops the "
           "run.");
  v.end_table();

  v.begin_table("spray", "The spray zone (analysis).");
  v.number("diameter", s.spray.diameter, Range::positive(), "m", "Spray circle diameter.");
  v.number("threshold", s.spray.threshold, {0, 1, false, true}, "-",
           "alpha above which a tablet counts as sprayed (paper: 0.5).");
  v.vec3_or_choice("center", s.spray.center, as_int(s.spray.center_mode), {"surface"}, 1, "m",
                   "\"surface\" = centre of the fitted free surface at the axial middle, or a "
                   "point [x, y, z] on the beam's axis (with a fixed direction the beam must "
                   "reach the drum).");
  v.vec3_or_choice("direction", s.spray.direction, as_int(s.spray.direction_mode),
                   {"surface-normal", "vertical"}, 2, "-",
                   "Spray direction (towards the bed): \"surface-normal\" (inward normal of the "
                   "fitted surface), \"vertical\" (along gravity), or a vector (which must "
                   "point downwards: a positive component along world.gravity).");
  v.number("smoothing", s.spray.smoothing, Range::non_negative(), "s",
           "Time constant of the running average of the surface fit that places a \"surface\" "
           "zone and a \"surface-normal\" direction (0 = each frame's own fit).");
  v.end_table();

  v.begin_table("analysis", "Coating statistics options.");
  v.number("start", s.analysis.start, Range::non_negative(), "s",
           "Skip this much rotation time before counting events.");
  v.number("debounce", s.analysis.debounce, Range::non_negative(), "s",
           "Events separated by less than this merge in the debounced statistics (0 = off).");
  v.int_list("alpha_trace_ids", s.analysis.alpha_trace_ids,
             "Tablet ids whose alpha(t) goes to alpha_trace.csv; [] = three chosen at the "
             "start: the highest tablets near the drum's axial middle, where the spray zone sits "
             "(the summary's alpha_trace_ids names them).");
  v.number("repose_tolerance_deg", s.analysis.repose_tolerance_deg, Range::positive(), "deg",
           "Steady state: the repose angle stays within this band of its final mean.");
  v.number("repose_window", s.analysis.repose_window, Range::non_negative(), "s",
           "Steady state: width of the centred moving average of the repose angle; 0 = two "
           "drum revolutions, at least 1 s.");
  v.number("cov_fit_start", s.analysis.cov_fit_start, Range::non_negative(), "s",
           "CoV(t) ~ t^b is fitted from this coating time (since analysis.start) to the end; "
           "0 = one fifth of the window.");
  v.end_table();

  v.begin_table("output", "What is written and how often.");
  v.number("trajectory_interval", s.output.trajectory_interval, Range::non_negative(), "s",
           "Interval of trajectory.csv frames (and one at the run's end when the interval does "
           "not divide the run); 0 = no trajectory.");
  v.number("sample_interval", s.output.sample_interval, Range::positive(), "s",
           "Analysis sampling interval (alpha per tablet; also sampled at the run's end, so the "
           "window ends at simulation.duration).");
  v.number("frame_interval", s.output.frame_interval, Range::non_negative(), "s",
           "Interval of PNG frames; 0 = no frames (a final snapshot is still written).");
  v.number("checkpoint_interval", s.output.checkpoint_interval, Range::non_negative(), "s",
           "Interval of checkpoints; 0 = none.");
  v.integer("trajectory_precision", s.output.trajectory_precision, Range::between(3, 17),
            "Significant digits in trajectory.csv (17 = exact round trip).");
  v.end_table();

  v.begin_table("render", "Off-screen rendering.");
  v.integer("width", s.render.width, Range::between(16, 8192), "Image width [px].");
  v.integer("height", s.render.height, Range::between(16, 8192), "Image height [px].");
  v.choice("camera", as_int(s.render.camera), {"end", "oblique", "nozzle"},
           "end: along the drum axis (cross-section); oblique: three-quarter view; nozzle: "
           "from the spray nozzle along the spray direction.");
  v.choice("color", as_int(s.render.color), {"uniform", "id", "alpha", "coating", "speed"},
           "Tablet colours: one colour, per-id, current alpha, accumulated surface time, speed.");
  v.end_table();

  v.begin_table("backend", "Backend-specific settings.");
  v.begin_table("bullet", "Bullet rigid-body backend.");
  v.number("dt", s.bullet.dt, Range::positive(), "s",
           "Bullet's longest internal step (each output interval is split into equal steps of at "
           "most dt); refused when a tablet could move more than its radius in one step.");
  v.integer("solver_iterations", s.bullet.solver_iterations, Range::between(1, 10000),
            "Sequential-impulse solver iterations.");
  v.boolean("split_impulse", s.bullet.split_impulse, "Split-impulse penetration recovery.");
  v.number("rolling_friction", s.bullet.rolling_friction, Range::non_negative(), "m",
           "Bullet rolling friction (a length).");
  v.choice("drum_shape", as_int(s.bullet.drum_shape), {"boxes", "mesh"},
           "Drum wall: a compound of wall_segments boxes (thick) or a triangle mesh.");
  v.integer("wall_segments", s.bullet.wall_segments, Range::between(8, 4096),
            "Facets around the circumference; the inner polygon's apothem is the drum radius.");
  v.number("restitution_threshold_steps", s.bullet.restitution_threshold_steps,
           Range::non_negative(), "-",
           "Contacts approaching slower than this x |g| dt are resting: no restitution (Bullet "
           "rebuilds sphere contacts every step and would bounce them each step); 0 = always.");
  v.end_table();
  v.end_table();
}

}  // namespace drumsim
