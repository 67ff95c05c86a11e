// The narrow interface every solver implements. A backend owns its private solver data (contact
// history, Bullet world, LIGGGHTS process) and advances the shared State under the shared Model.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/blob.h"
#include "core/contact_history.h"
#include "core/model.h"

namespace drumsim {

// How the LIGGGHTS backend drives its external process (see backends/liggghts/liggghts_backend.h).
enum class LiggghtsWalls {
  kPrimitive,  // analytic cylinder + static end-wall meshes with a surface velocity (fast)
  kMesh,       // the whole drum as an STL mesh turned by fix move/mesh rotate (classic deck)
};

struct LiggghtsOptions {
  std::string work_dir;          // deck, data, meshes, dumps and logs go here (created)
  std::string title;             // scene name, for the deck's comments
  int procs = 1;                 // MPI processes; > 1 runs `mpirun -np procs liggghts`
  bool export_only = false;      // write the deck and stop: init() runs nothing, step() throws
  bool keep_dumps = false;       // keep every dump frame (default: delete each once replayed)
  LiggghtsWalls walls = LiggghtsWalls::kPrimitive;
  std::int64_t total_steps = 0;  // steps the runner will take (the deck runs exactly these)
  std::int64_t frame_every = 0;  // the runner only stops at multiples of this (0 = at the end)
};

struct BackendOptions {
  int threads = 1;
  BulletDef bullet;          // used by the Bullet backend only
  LiggghtsOptions liggghts;  // used by the LIGGGHTS backend only
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string_view name() const = 0;
  // Refuses (InputError) settings this backend cannot run with `model` (its dt, size): the check
  // init() makes first, for callers that run several backends and want all checked up front.
  virtual void check_settings(const Model&) const {}
  // Takes the model and the initial state; called once before stepping.
  virtual void init(const Model& model, const State& initial) = 0;
  // Advances `state` by n_steps of model.dt, writing positions, velocities, angular velocities,
  // orientations, time, step and drum angle back. Throws RunError on instability.
  virtual void step(const Model& model, State& state, int n_steps) = 0;
  // The contacts' tangential springs now, by tablet index, for a run that continues from this
  // state in another backend (the rotation after settling); empty when the backend keeps none
  // in that form.
  virtual ContactHistory contact_history() const { return {}; }
  // Continues from those springs: after init(), before the first step. Bullet and LIGGGHTS
  // ignore them (their contacts start unloaded); the DEM takes every listed pair's and wall's.
  // Throws InputError when they do not fit the model (tablet or wall counts).
  virtual void set_contact_history(const ContactHistory&) {}
  // Largest overlap / min(R_i, R_j) seen since init (0 for backends that cannot tell).
  virtual double max_overlap_ratio() const = 0;
  // The integration steps the backend itself has taken since init, or -1 when they are the
  // run's steps of model.dt (DEM, LIGGGHTS). Bullet takes its own (backend.bullet.dt): speeds in
  // particle-steps count those, as compare's did (the summary and progress line counted the
  // DEM's step for it, 5.7x more).
  virtual std::int64_t own_steps() const { return -1; }
  // Checkpoints: the backend's private state (contact history, neighbour list, forces), so that
  // init + load continues bit-identically. Backends that cannot return false.
  virtual bool can_checkpoint() const { return false; }
  virtual void save(BlobWriter&) const {}
  virtual void load(const Model&, BlobReader&) {}
};

// "dem", "bullet" (when built), "liggghts" (always built; its init() fails when the binary is
// absent). Throws InputError for an unknown or unavailable name.
std::unique_ptr<Backend> make_backend(std::string_view name, const BackendOptions& options);
std::vector<std::string> backend_names();
// Why backend `name` cannot run on this machine: not built in, or an external program it needs
// is missing (LIGGGHTS). "" when it can.
std::string backend_unavailable(std::string_view name);

}  // namespace drumsim
