// Helpers for DEM tests: tiny hand-built scenes stepped through the real backend.
#pragma once
#include <memory>
#include <vector>

#include "backends/backend.h"
#include "core/model.h"
#include "core/scene.h"
#include "core/timestep.h"

namespace drumsim::test {

// A scene with no drum, no gravity and the paper's material, e and mu set on both materials.
inline Scene bare_scene(double e, double mu) {
  Scene s;
  s.drum.enabled = false;
  s.world.gravity = {0, 0, 0};
  s.tablet_material.restitution = s.wall_material.restitution = e;
  s.tablet_material.friction = s.wall_material.friction = mu;
  return s;
}

struct Sim {
  Model model;
  State state;
  std::unique_ptr<Backend> backend;

  Sim(const Scene& scene, const TabletSet& t, double dt, int threads = 1) {
    model = compile_model(scene, t.radius, dt);
    state = make_state(t);
    BackendOptions o;
    o.threads = threads;
    backend = make_backend("dem", o);
    backend->init(model, state);
  }
  void step(int n = 1) { backend->step(model, state, n); }
  Vec3 x(int i) const { return state.position(i); }
  Vec3 v(int i) const { return state.velocity(i); }
  Vec3 w(int i) const { return Vec3::load(&state.omega[3 * i]); }
};

inline TabletSet tablets(std::vector<Vec3> pos, std::vector<Vec3> vel, double radius) {
  TabletSet t;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    t.id.push_back(static_cast<int>(i));
    t.radius.push_back(radius);
    for (double c : {pos[i].x, pos[i].y, pos[i].z}) t.pos.push_back(c);
    for (double c : {vel[i].x, vel[i].y, vel[i].z}) t.vel.push_back(c);
    for (int d = 0; d < 3; ++d) t.omega.push_back(0);
  }
  return t;
}

inline double mass_of(const Scene& s, double r) {
  return s.tablet_material.density * 4.0 / 3.0 * 3.141592653589793 * r * r * r;
}

}  // namespace drumsim::test
