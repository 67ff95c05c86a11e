// The narrow interface every solver implements. A backend owns its private solver data (contact
// history, Bullet world, LIGGGHTS process) and advances the shared State under the shared Model.
#pragma once
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/blob.h"
#include "core/model.h"

namespace drumsim {

struct BackendOptions {
  int threads = 1;
  BulletDef bullet;  // used by the Bullet backend only
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string_view name() const = 0;
  // Takes the model and the initial state; called once before stepping.
  virtual void init(const Model& model, const State& initial) = 0;
  // Advances `state` by n_steps of model.dt, writing positions, velocities, angular velocities,
  // orientations, time, step and drum angle back. Throws RunError on instability.
  virtual void step(const Model& model, State& state, int n_steps) = 0;
  // Largest overlap / min(R_i, R_j) seen since init (0 for backends that cannot tell).
  virtual double max_overlap_ratio() const = 0;
  // Checkpoints: the backend's private state (contact history, neighbour list, forces), so that
  // init + load continues bit-identically. Backends that cannot return false.
  virtual bool can_checkpoint() const { return false; }
  virtual void save(BlobWriter&) const {}
  virtual void load(const Model&, BlobReader&) {}
};

// "dem", "bullet" (when built). Throws InputError for an unknown or unavailable name.
std::unique_ptr<Backend> make_backend(std::string_view name, const BackendOptions& options);
std::vector<std::string> backend_names();

}  // namespace drumsim
