// The LIGGGHTS input deck for one rotation run: a scene's Model and the prepared State turned
// into files (input script, data file, STL meshes, run script), built in memory so that tests
// can read them without a file system or a LIGGGHTS binary.
//
// Physics mapping (reference/contact-model.md; docs/liggghts.md has the full table):
//   tablets = atom type 1, walls = atom type 2; E, nu per type; e, mu per type pair
//   (tablet-tablet from the tablet material, tablet-wall from the wall material; e is the value
//   whose LIGGGHTS damping equals drumsim's calibrated alpha*, see liggghts_restitution);
//   `pair_style gran model hertz tangential history limitForce on` = our normal law (alpha* =
//   sqrt(5) beta with m*) and the Mindlin spring with eta_t = 2 sqrt(5/6) |beta| sqrt(m* k_t);
//   `fix nve/sphere` = our velocity Verlet; same dt, gravity, initial positions and velocities.
// Walls, LiggghtsWalls::kPrimitive (default): the analytic `zcylinder` primitive. LIGGGHTS takes
//   the wall velocity of a primitive at the tablet centre (Omega x r_centre), ours at the contact
//   point, so the deck turns it at Omega R_d / (R_d - mean radius): exact at the contact point
//   for equal tablets. Rotating end walls are static disc meshes with `surface_ang_vel`;
//   stationary ones `zplane` primitives.
// Walls, LiggghtsWalls::kMesh: cylinder and end discs as STL meshes turned by
//   `fix move/mesh rotate` — the classic LIGGGHTS drum, slower (mesh neighbour lists rebuilt as
//   the mesh turns) and faceted, for comparison and as a template for CAD drums.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "backends/backend.h"
#include "core/model.h"

namespace drumsim::liggghts {

// File names inside the work directory.
inline constexpr const char* kDeckFile = "in.drumsim";
inline constexpr const char* kDataFile = "data.drumsim";
inline constexpr const char* kRunScript = "run.sh";
inline constexpr const char* kLogFile = "log.liggghts";
inline constexpr const char* kScreenFile = "screen.liggghts";
inline constexpr const char* kDumpDir = "post";
inline constexpr int kDumpPad = 10;        // digits of the step in dump file names
inline constexpr int kTabletType = 1;
inline constexpr int kWallType = 2;
inline constexpr int kDumpDigits = 17;     // significant digits of dumped reals (exact doubles)

struct DeckSpec {
  std::string title;              // scene name, for comments
  std::int64_t total_steps = 0;   // rotation steps to run
  std::int64_t dump_every = 0;    // steps between dump frames (also dumped: step 0 and the end)
  LiggghtsWalls walls = LiggghtsWalls::kPrimitive;
  int procs = 1;                  // default process count written into run.sh
};

struct DeckFile {
  std::string path;      // relative to the work directory
  std::string contents;
};

// Throws InputError when the model uses something the LIGGGHTS deck cannot express (names the
// scene key and what to set instead).
void check_supported(const Model& model);

// All files of the deck. Atom ids are tablet id + kIdOffset (LIGGGHTS ids start at 1).
inline constexpr int kIdOffset = 1;
std::vector<DeckFile> build_deck(const Model& model, const State& state, const DeckSpec& spec);

// Writes the files into dir (creating sub-directories and the dump directory).
void write_deck(const std::vector<DeckFile>& files, const std::string& dir);

// "post/dump.0000001234.liggghts": the frame LIGGGHTS writes at `step` (relative path).
std::string dump_path(std::int64_t step);

// The coefficientRestitution LIGGGHTS needs so that its closed-form damping ratio equals the
// pair law's calibrated alpha* (= the scene's e with contact.damping_calibration = closed-form).
double liggghts_restitution(const PairLaw& law);

// The wall speed-up factor R_d / (R_d - mean radius) the primitive cylinder is turned with.
double primitive_wall_factor(const Model& model);

}  // namespace drumsim::liggghts
