#include "backends/liggghts/deck.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <utility>

#include "backends/liggghts/stl_mesh.h"
#include "core/error.h"
#include "io/atomic_file.h"

namespace drumsim::liggghts {
namespace {

// printf into a std::string.
__attribute__((format(printf, 2, 3))) void appendf(std::string& out, const char* fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (n < static_cast<int>(sizeof buf)) {
    out.append(buf, n);
    return;
  }
  std::string big(n + 1, '\0');
  va_start(ap, fmt);
  std::vsnprintf(big.data(), big.size(), fmt, ap);
  va_end(ap);
  out.append(big.data(), n);
}

// Young's modulus and Poisson ratio of the tablet and wall materials, recovered from the
// Model's effective moduli (the numbers the DEM kernel uses), so both backends share E*, G*:
//   identical spheres: E* = E / (2 (1 - nu^2)), G* = E / (4 (2 - nu)(1 + nu));
//   wall: 1/E*_tw - (1 - nu_t^2)/E_t = (1 - nu_w^2)/E_w, 1/G*_tw - 2(2-nu_t)(1+nu_t)/E_t =
//   2 (2 - nu_w)(1 + nu_w)/E_w.
struct Materials {
  double e_tablet = 0, nu_tablet = 0, e_wall = 0, nu_wall = 0;
};

Materials recover_materials(const Model& m) {
  Materials r;
  const double ratio = m.tablet_tablet.g_star / m.tablet_tablet.e_star;  // (1-nu)/(2(2-nu))
  r.nu_tablet = (1 - 4 * ratio) / (1 - 2 * ratio);
  r.e_tablet = 2 * (1 - r.nu_tablet * r.nu_tablet) * m.tablet_tablet.e_star;
  const double a = 1 / m.tablet_wall.e_star - (1 - r.nu_tablet * r.nu_tablet) / r.e_tablet;
  const double b = 1 / m.tablet_wall.g_star -
                   2 * (2 - r.nu_tablet) * (1 + r.nu_tablet) / r.e_tablet;
  const double q = b / (2 * a);  // (2 - nu_w) / (1 - nu_w)
  r.nu_wall = (q - 2) / (q - 1);
  r.e_wall = (1 - r.nu_wall * r.nu_wall) / a;
  return r;
}

double mean_radius(const Model& m) {
  double s = 0;
  for (double r : m.radius) s += r;
  return s / m.n;
}

// Half-width of the simulation box around the drum: the mesh corners plus room for a tablet.
double box_margin(const Model& m) { return 2 * m.r_max + 0.05 * m.drum_radius; }

std::string data_file(const Model& m, const State& s, const DeckSpec& spec) {
  const double hx = m.drum_radius + box_margin(m), hz = m.drum_half_length + box_margin(m);
  std::string out;
  out.reserve(static_cast<std::size_t>(s.n) * 220 + 512);
  appendf(out, "LIGGGHTS data file by drumsim: scene %s, %d tablets at rotation start (t = 0)\n\n",
          spec.title.c_str(), s.n);
  appendf(out, "%d atoms\n2 atom types\n\n", s.n);
  appendf(out, "%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\n", -hx, hx, -hx,
          hx, -hz, hz);
  // Atoms (style granular): atom-ID atom-type diameter density x y z.
  out += "Atoms\n\n";
  for (int i = 0; i < s.n; ++i) {
    const double r = m.radius[i];
    const double density = m.mass[i] / (4.0 / 3.0 * std::numbers::pi * r * r * r);
    appendf(out, "%d %d %.17g %.17g %.17g %.17g %.17g\n", s.id[i] + kIdOffset, kTabletType, 2 * r,
            density, s.pos[3 * i], s.pos[3 * i + 1], s.pos[3 * i + 2]);
  }
  // Velocities (style granular): atom-ID vx vy vz wx wy wz.
  out += "\nVelocities\n\n";
  for (int i = 0; i < s.n; ++i)
    appendf(out, "%d %.17g %.17g %.17g %.17g %.17g %.17g\n", s.id[i] + kIdOffset, s.vel[3 * i],
            s.vel[3 * i + 1], s.vel[3 * i + 2], s.omega[3 * i], s.omega[3 * i + 1],
            s.omega[3 * i + 2]);
  return out;
}

// The wall fixes and the meshes they read.
struct Walls {
  std::string commands;
  std::vector<DeckFile> meshes;
};

Walls wall_commands(const Model& m, const DeckSpec& spec) {
  Walls w;
  const char* model = "wall/gran model hertz tangential history";
  const double h = m.drum_half_length;
  const bool ends = m.end_walls != EndWalls::kNone;
  const bool ends_turn = m.end_walls == EndWalls::kRotating && m.omega != 0;
  const int facets = drum_facets(m.drum_radius, m.r_min);
  std::vector<std::string> mesh_ids;
  std::string& c = w.commands;
  auto add_mesh = [&](const std::string& id, const std::vector<Triangle>& tris,
                      const std::string& extra) {
    w.meshes.push_back({"meshes/" + id + ".stl", to_ascii_stl(tris, id)});
    appendf(c, "fix %s all mesh/surface file meshes/%s.stl type %d%s\n", id.c_str(), id.c_str(),
            kWallType, extra.c_str());
    mesh_ids.push_back(id);
  };
  std::string spin;  // surface velocity of a static mesh turning with the drum
  appendf(spin, " surface_ang_vel origin 0 0 0 axis 0 0 1 omega ${omega}");

  if (spec.walls == LiggghtsWalls::kPrimitive) {
    // Analytic cylinder; its wall velocity is taken at the tablet centre, hence the factor.
    c += "# Drum: analytic cylinder turned at omega * R_d / (R_d - mean tablet radius), so that\n"
         "# the wall velocity LIGGGHTS takes at the tablet centre is Omega x r at the contact.\n";
    appendf(c, "variable wall_omega equal %.17g\n", m.omega * primitive_wall_factor(m));
    appendf(c, "fix drum all %s primitive type %d zcylinder %.17g 0 0%s limitForce on\n", model,
            kWallType, m.drum_radius, m.omega != 0 ? " shear x ${wall_omega}" : "");
    if (ends && !ends_turn) {
      appendf(c, "fix end_lo all %s primitive type %d zplane %.17g limitForce on\n", model,
              kWallType, -h);
      appendf(c, "fix end_hi all %s primitive type %d zplane %.17g limitForce on\n", model,
              kWallType, h);
    } else if (ends) {
      c += "# Rotating end walls: static discs whose surface moves with the drum.\n";
      add_mesh("end_lo", disc_mesh(m.drum_radius, -h, facets, true), spin);
      add_mesh("end_hi", disc_mesh(m.drum_radius, h, facets, false), spin);
    }
  } else {
    // Whole drum as meshes turned about the axis by fix move/mesh.
    const double apothem = area_equivalent_apothem(m.drum_radius, facets);
    const int rings = std::max(1, static_cast<int>(std::lround(2 * h / (8 * m.r_max))));
    appendf(c, "# Drum: %d-facet prism (apothem %.6g m, area-equivalent), %d rings\n", facets,
            apothem, rings);
    add_mesh("drum", cylinder_mesh(apothem, h, facets, rings), "");
    if (ends) {
      add_mesh("end_lo", disc_mesh(apothem, -h, facets, true), "");
      add_mesh("end_hi", disc_mesh(apothem, h, facets, false), "");
    }
  }
  // Static planes: the polygon where each cuts the box.
  const double hx = m.drum_radius + box_margin(m), hz = h + box_margin(m);
  for (std::size_t p = 0; p < m.planes.size(); ++p) {
    auto tris = plane_mesh(m.planes[p], {-hx, -hx, -hz}, {hx, hx, hz});
    if (!tris.empty()) add_mesh("plane" + std::to_string(p), tris, "");
  }
  if (!mesh_ids.empty()) {
    appendf(c, "fix walls all %s mesh n_meshes %zu meshes", model, mesh_ids.size());
    for (const auto& id : mesh_ids) c += " " + id;
    c += " limitForce on\n";
  }
  if (spec.walls == LiggghtsWalls::kMesh && m.omega != 0) {
    const double period = 2 * std::numbers::pi / std::abs(m.omega);
    const int sign = m.omega > 0 ? 1 : -1;
    appendf(c, "fix turn_drum all move/mesh mesh drum rotate origin 0 0 0 axis 0 0 %d period %.17g\n",
            sign, period);
    if (ends_turn)
      for (const char* id : {"end_lo", "end_hi"})
        appendf(c, "fix turn_%s all move/mesh mesh %s rotate origin 0 0 0 axis 0 0 %d period %.17g\n",
                id, id, sign, period);
  }
  return w;
}

}  // namespace

double liggghts_restitution(const PairLaw& law) {
  // LIGGGHTS: beta = ln e / sqrt(ln^2 e + pi^2), dashpot sqrt(5) |beta| with m* (contact-model.md);
  // drumsim's calibrated alpha* = sqrt(5) |beta|, so ln e = -pi beta / sqrt(1 - beta^2).
  const double beta = law.alpha_star / std::sqrt(5.0);
  if (beta >= 1) return 0;
  return std::exp(-std::numbers::pi * beta / std::sqrt(1 - beta * beta));
}

double primitive_wall_factor(const Model& m) {
  return m.drum_radius / (m.drum_radius - mean_radius(m));
}

std::string dump_path(std::int64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s/dump.%0*lld.liggghts", kDumpDir, kDumpPad,
                static_cast<long long>(step));
  return buf;
}

void check_supported(const Model& m) {
  // (key: the scene key it is about, for the caller to say where it was given)
  auto refuse = [](const std::string& what, const char* key) {
    throw InputError("--backend liggghts: " + what + " (or use --backend dem)", key);
  };
  if (m.n < 1) refuse("the scene has no tablets", "");
  if (!m.drum_enabled)
    refuse("drum.enabled = false is not supported: the deck models a drum", "drum.enabled");
  if (m.tangential_damping != TangentialDamping::kHertzMindlin)
    refuse("contact.tangential_damping = \"tsuji\" has no LIGGGHTS equivalent; set "
           "\"hertz-mindlin\"",
           "contact.tangential_damping");
  if (m.slip_direction != SlipDirection::kSpring)
    refuse("contact.slip_direction = \"velocity\" has no LIGGGHTS equivalent; set \"spring\"",
           "contact.slip_direction");
  for (const PairLaw* law : {&m.tablet_tablet, &m.tablet_wall})
    if (liggghts_restitution(*law) <= 0.05 || law->restitution > 1)
      refuse("LIGGGHTS needs 0.05 < coefficientRestitution <= 1; restitution " +
                 std::to_string(law->restitution) + " calibrates to " +
                 std::to_string(liggghts_restitution(*law)),
             law == &m.tablet_tablet ? "material.tablet.restitution"
                                     : "material.wall.restitution");
  const Materials mat = recover_materials(m);
  const std::pair<double, const char*> poisson[] = {
      {mat.nu_tablet, "material.tablet.poisson_ratio"},
      {mat.nu_wall, "material.wall.poisson_ratio"}};
  for (const auto& [nu, key] : poisson)
    if (!(nu >= -1e-12 && nu <= 0.5 + 1e-12))
      refuse("LIGGGHTS needs 0 <= poisson_ratio <= 0.5 (got " + std::to_string(nu) + ")", key);
  if (!(mat.e_wall > 0) || !std::isfinite(mat.e_wall))
    refuse("the wall material's Young's modulus must be finite and positive",
           "material.wall.youngs_modulus");
}

std::vector<DeckFile> build_deck(const Model& m, const State& s, const DeckSpec& spec) {
  check_supported(m);
  if (spec.total_steps < 1) throw InputError("--backend liggghts: nothing to run (0 steps)");
  const std::int64_t every = spec.dump_every > 0 ? spec.dump_every : spec.total_steps;
  const Materials mat = recover_materials(m);
  const PairLaw& tt = m.tablet_tablet;
  const PairLaw& tw = m.tablet_wall;
  const Walls walls = wall_commands(m, spec);
  const double g = norm(m.gravity);
  const std::int64_t thermo_every = std::max<std::int64_t>(1, std::llround(0.1 / m.dt));

  std::string in;
  appendf(in,
          "# LIGGGHTS input deck written by drumsim for scene \"%s\": %d tablets, %lld steps.\n"
          "# Same physics as drumsim's DEM kernel (docs/liggghts.md): Hertz normal force,\n"
          "# Mindlin tangential spring with history, Coulomb friction, SI units, drum axis z.\n"
          "#   run here:     liggghts -in %s -log %s\n"
          "#   on N cores:   mpirun -np N liggghts -in %s -log %s   (or ./%s N)\n"
          "#   frames:       %s/dump.<step>.liggghts, t = step * dt since the drum started\n"
          "#   atom ids:     tablet id + %d; type %d = tablets, type %d = walls\n\n",
          spec.title.c_str(), m.n, static_cast<long long>(spec.total_steps), kDeckFile, kLogFile,
          kDeckFile, kLogFile, kRunScript, kDumpDir, kIdOffset, kTabletType, kWallType);
  appendf(in, "variable dt         equal %.17g   # time step [s]\n", m.dt);
  appendf(in, "variable nsteps     equal %lld   # rotation steps (%.6g s)\n",
          static_cast<long long>(spec.total_steps), spec.total_steps * m.dt);
  appendf(in, "variable dumpevery  equal %lld   # steps between frames (%.6g s)\n",
          static_cast<long long>(every), every * m.dt);
  appendf(in, "variable omega      equal %.17g   # drum angular speed about +z [rad/s]\n\n",
          m.omega);
  in += "units           si\n"
        "atom_style      granular\n"
        "atom_modify     map array\n";
  in += m.end_walls == EndWalls::kNone ? "boundary        m m m\n" : "boundary        f f f\n";
  in += "newton          off\n"
        "communicate     single vel yes\n"
        "processors      1 1 *     # slabs along the axis: every slab holds the same bed\n"
        "soft_particles  yes       # allow E below 5e6 Pa (the paper's soft tablets)\n\n";
  appendf(in, "read_data       %s\n\n", kDataFile);
  appendf(in, "neighbor        %.17g bin\nneigh_modify    delay 0\n\n", 0.2 * m.r_max);
  in += "# Materials: E and nu per type; e and mu per type pair (tablet-tablet from the tablet\n"
        "# material, tablet-wall from the wall material). LIGGGHTS forms E*, G* as drumsim does.\n"
        "# coefficientRestitution is the e whose LIGGGHTS damping equals drumsim's calibrated\n"
        "# dashpot alpha* (contact.damping_calibration), so impacts rebound alike in both.\n";
  appendf(in, "fix m1 all property/global youngsModulus peratomtype %.15g %.15g\n", mat.e_tablet,
          mat.e_wall);
  appendf(in, "fix m2 all property/global poissonsRatio peratomtype %.15g %.15g\n",
          mat.nu_tablet, mat.nu_wall);
  appendf(in,
          "fix m3 all property/global coefficientRestitution peratomtypepair 2 %.15g %.15g "
          "%.15g %.15g\n",
          liggghts_restitution(tt), liggghts_restitution(tw), liggghts_restitution(tw),
          liggghts_restitution(tw));
  appendf(in,
          "fix m4 all property/global coefficientFriction peratomtypepair 2 %.15g %.15g %.15g "
          "%.15g\n\n",
          tt.mu, tw.mu, tw.mu, tw.mu);
  in += "pair_style      gran model hertz tangential history limitForce on\n"
        "pair_coeff      * *\n"
        "timestep        ${dt}\n\n";
  if (g > 0)
    appendf(in, "fix gravity all gravity %.17g vector %.17g %.17g %.17g\n\n", g,
            m.gravity.x / g, m.gravity.y / g, m.gravity.z / g);
  in += walls.commands;
  in += "\nfix integrate all nve/sphere\n\n";
  appendf(in,
          "thermo          %lld\n"
          "thermo_style    custom step atoms ke cpu\n"
          "thermo_modify   lost error norm no\n\n",
          static_cast<long long>(thermo_every));
  // Frames: one file per dumped step, sorted by id, full precision.
  const char* cols = "id type radius x y z vx vy vz omegax omegay omegaz";
  std::string fmt = "%d %d";
  for (int k = 0; k < 10; ++k) appendf(fmt, " %%.%dg", kDumpDigits);
  appendf(in, "dump frames all custom ${dumpevery} %s/dump.*.liggghts %s\n", kDumpDir, cols);
  appendf(in, "dump_modify frames sort id pad %d format \"%s\"\n\n", kDumpPad, fmt.c_str());
  in += "run             ${nsteps}\n";
  if (spec.total_steps % every != 0) {
    // The last frame falls between dumps: write it explicitly, named like the others.
    const std::string last = dump_path(spec.total_steps);
    appendf(in, "write_dump all custom %s %s modify sort id format \"%s\"\n", last.c_str(),
            cols, fmt.c_str());
  }

  std::string run_sh;
  appendf(run_sh,
          "#!/bin/sh\n"
          "# Runs this deck: ./%s [processes] (default %d). LIGGGHTS and MPI from your system,\n"
          "# e.g. Debian: apt-get install liggghts. Set LIGGGHTS=/path/to/liggghts to choose one.\n"
          "cd \"$(dirname \"$0\")\" || exit 1\n"
          "np=${1:-%d}\n"
          "mkdir -p %s\n"
          "if [ \"$np\" -gt 1 ]; then\n"
          "  exec mpirun -np \"$np\" \"${LIGGGHTS:-liggghts}\" -in %s -log %s\n"
          "else\n"
          "  # Open MPI: no orted daemon for a single process (drumsim does the same).\n"
          "  exec env OMPI_MCA_ess_singleton_isolated=1 \"${LIGGGHTS:-liggghts}\" -in %s -log %s\n"
          "fi\n",
          kRunScript, spec.procs, spec.procs, kDumpDir, kDeckFile, kLogFile, kDeckFile, kLogFile);

  std::vector<DeckFile> files;
  files.push_back({kDeckFile, std::move(in)});
  files.push_back({kDataFile, data_file(m, s, spec)});
  files.push_back({kRunScript, std::move(run_sh)});
  for (const DeckFile& f : walls.meshes) files.push_back(f);
  return files;
}

void write_deck(const std::vector<DeckFile>& files, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir) / kDumpDir, ec);
  if (ec) throw InputError(dir + ": cannot create the LIGGGHTS work directory: " + ec.message());
  for (const DeckFile& f : files) {
    const fs::path p = fs::path(dir) / f.path;
    fs::create_directories(p.parent_path(), ec);
    write_file_atomic(p.string(), f.contents);
    if (f.path == kRunScript)
      fs::permissions(p, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                      fs::perm_options::add, ec);
  }
}

}  // namespace drumsim::liggghts
