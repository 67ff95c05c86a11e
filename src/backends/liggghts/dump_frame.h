// Reads the frames of a LIGGGHTS/LAMMPS `dump custom` text file (ITEM: blocks).
// A private stand-in until io/lammps_dump.h (the analysis library's reader) lands; the backend
// then uses that one and this file goes.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "core/frame.h"

namespace drumsim::liggghts {

// Calls on_frame(frame, timestep) for each frame in the file. Columns are found by name (id,
// radius, x y z, vx vy vz, omegax omegay omegaz; radius and the velocities may be absent).
// frame.t is the LIGGGHTS timestep (the file does not hold dt). Throws RunError naming the file
// and line on malformed input.
void read_dump_frames(const std::string& path,
                      const std::function<void(const Frame&, std::int64_t)>& on_frame);

}  // namespace drumsim::liggghts
