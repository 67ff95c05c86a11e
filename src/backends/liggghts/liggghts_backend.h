// The LIGGGHTS backend: the same scene run by the open-source MPI DEM engine LIGGGHTS 3.x.
//
// Design. LIGGGHTS is an external program, so the backend does not step it; it runs the whole
// rotation at once and replays what it wrote:
//   init()  writes the deck into options.liggghts.work_dir (input script in.drumsim, data file
//           with the prepared packing, STL meshes, run.sh; deck.h has the physics mapping) and
//           starts `liggghts` — or `mpirun -np N liggghts` — on it, in the background. The deck
//           runs exactly total_steps and dumps one file per frame, post/dump.<step>.liggghts,
//           every frame_every steps (the greatest common divisor of the observers' intervals,
//           which is where the runner stops) and at the last step.
//   step(n) waits until the frame of the target step is complete (the next frame exists or the
//           process has ended), reads it (io/lammps_dump.h) and writes positions, velocities
//           and angular velocities into the State; time, step and drum angle advance as in the
//           DEM kernel.
//           Observers therefore see exactly the frames LIGGGHTS produced, while LIGGGHTS keeps
//           computing ahead. Orientations, which LIGGGHTS does not track for spheres, are
//           integrated from the replayed angular velocities (trapezoid rule between frames).
//           Replayed frames are deleted unless keep_dumps. The largest overlap in the
//           replayed frames feeds max_overlap_ratio() and the instability guard.
// export_only: init() writes the deck and returns; nothing runs (copy the directory to a
//   cluster; docs/liggghts.md).
// The binary is looked up at init(): $DRUMSIM_LIGGGHTS or `liggghts` on PATH (and
// $DRUMSIM_MPIRUN or `mpirun` for procs > 1); absent, init() throws InputError saying how to
// install it.
#pragma once
#include <memory>
#include <string>

#include "backends/backend.h"

namespace drumsim {

std::unique_ptr<Backend> make_liggghts_backend(const BackendOptions& options);

// Why LIGGGHTS cannot run here (no executable found), with how to install it; "" when it can.
std::string liggghts_missing();
// True when a liggghts executable can be found (for tests that skip without it).
bool liggghts_available();

}  // namespace drumsim
