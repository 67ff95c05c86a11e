// Tablet tables as CSV: the initial-state file (header id,x,y,z,vx,vy,vz,wx,wy,wz,r) and the
// trajectory (header t,id,x,y,z,vx,vy,vz,wx,wy,wz,r, frames in time order).
#pragma once
#include <functional>
#include <istream>
#include <span>
#include <string>
#include <vector>

#include "core/contact_history.h"
#include "core/frame.h"
#include "core/model.h"
#include "io/atomic_file.h"

namespace drumsim {

inline constexpr const char* kInitialHeader = "id,x,y,z,vx,vy,vz,wx,wy,wz,r";
inline constexpr const char* kTrajectoryHeader = "t,id,x,y,z,vx,vy,vz,wx,wy,wz,r";

// Reads an initial-state CSV. Throws InputError naming file:line and column for a missing file,
// bad header, bad number, NaN/inf, non-positive radius or duplicate id.
TabletSet read_initial_csv(const std::string& path);
TabletSet read_initial_csv(std::istream& in, const std::string& name);
void write_initial_csv(const std::string& path, const State& s, const Model& m);

// The contacts' tangential springs by tablet id (tablets.initial_contacts): one row per non-zero
// spring, kind 0 a pair (other = the partner's id; the spring is on id's side, the partner's is
// its negative), kind 1 a wall (other = the wall: 0 the cylinder, 1 the low end wall, 2 the high
// one, 3 + k plane k). `id` gives each tablet index's id.
inline constexpr const char* kContactsHeader = "kind,id,other,sx,sy,sz";
void write_contacts_csv(const std::string& path, const ContactHistory& h,
                        std::span<const int> id);
// Reads it for the tablets with these ids and `walls` walls per tablet. Throws InputError naming
// file:line for a bad header or number, an unknown kind, id or wall, a pair of a tablet with
// itself, a contact given twice, or one that `apart` (when given) finds not touching: it gets
// (kind, tablet index, partner index or wall) and returns why, or "" when they touch.
using ContactCheck = std::function<std::string(int kind, int i, int other)>;
ContactHistory read_contacts_csv(const std::string& path, std::span<const int> id, int walls,
                                 const ContactCheck& apart = {});

// Appends one frame to an open trajectory file (header written by the caller).
void write_trajectory_frame(AtomicFile& f, const FrameView& frame, int precision);

// Streams the frames of a trajectory CSV to `on_frame`. Throws InputError on malformed input.
void read_trajectory_csv(const std::string& path, const std::function<void(const Frame&)>& on_frame);
void read_trajectory_csv(std::istream& in, const std::string& name,
                         const std::function<void(const Frame&)>& on_frame);

}  // namespace drumsim
