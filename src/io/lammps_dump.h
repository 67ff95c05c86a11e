// LAMMPS / LIGGGHTS `dump custom` text files, one or more snapshots:
//   ITEM: TIMESTEP          <step>
//   ITEM: NUMBER OF ATOMS   <n>
//   ITEM: BOX BOUNDS ...    three lines "lo hi" (or "lo hi tilt" for a triclinic box)
//   ITEM: ATOMS <columns>   n rows
// Columns may come in any order; needed are id, a position (x y z, or unwrapped xu yu zu, or
// scaled xs ys zs / xsu ysu zsu in an orthogonal box) and radius or diameter. vx vy vz and
// omegax omegay omegaz are read when present; other columns (type, mass, f*, ...) are ignored,
// as are ITEM: TIME / UNITS and unknown items. Units are taken as they are (drumsim: SI).
// Each frame is delivered sorted by id (LAMMPS writes atoms in processor order).
// Frame::t is the TIMESTEP value, a step count: the caller multiplies by the run's dt.
// Malformed input throws InputError naming file:line.
#pragma once
#include <functional>
#include <istream>
#include <string>

#include "core/frame.h"

namespace drumsim {

void read_lammps_dump(const std::string& path, const std::function<void(const Frame&)>& on_frame);
// The same from a stream; `name` stands for the file in error messages.
void read_lammps_dump(std::istream& in, const std::string& name,
                      const std::function<void(const Frame&)>& on_frame);

// True when the file's first non-blank line starts with "ITEM:" (a dump, not a CSV).
bool looks_like_lammps_dump(const std::string& path);

}  // namespace drumsim
