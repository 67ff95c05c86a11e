// The Bullet world of one run: tablets as dynamic spheres, the drum as a kinematic body driven
// every internal step, planes as static bodies.
//
// Design notes (the pitfalls are measured in docs/bullet.md):
// - SI metres in double precision. The broadphase margin (gDbvtMargin) and the contact breaking
//   threshold (gContactBreakingThreshold, made absolute) are 0.1 r_min: Bullet's defaults
//   (5 cm, 2 cm) would put every sphere pair in the pair cache.
// - Wall contacts are then speculative up to 0.1 r ahead of the wall, which keeps the bed out
//   of the wall and lets a resting contact keep its warm start. But Bullet subtracts the
//   remaining gap / dt from the restitution bounce, so a tablet dropped on a plane would hardly
//   rebound (measured h1/h0 = 1e-5 instead of e^2 = 0.81). Before each solve, a contact whose
//   gap closes within the step is therefore set to touching (it bounces with exactly e v), and
//   one that stays open gets no restitution, only the speculative limit.
//   (Without speculative contacts, i.e. threshold 0, the restitution is right but tablets are
//   pressed through the end walls within 0.2 s.)
// - Pair restitution and friction are the scene's values: a combiner returns the wall's value
//   for tablet-wall contacts and the tablet's for tablet-tablet ones, never a product.
// - Restitution applies to every impact faster than k |g| dt (k =
//   backend.bullet.restitution_threshold_steps, default 5; Bullet's default is a fixed 0.2 m/s,
//   which would switch it off for most drum impacts). Slower contacts are resting contacts:
//   Bullet rebuilds every sphere-sphere contact each step, so without the threshold a bed at
//   rest is bounced with e every step and flows like a liquid at large dt (docs/bullet.md).
//   Split impulse corrects any penetration deeper than 1 um without adding energy; nothing
//   sleeps.
// - The drum has no motion state: a pre-tick callback sets its pose (angle omega t at the start
//   of the step) and its velocity (omega about +z) before each internal step, because Bullet
//   recomputes a kinematic body's velocity only once per stepSimulation call.
// - Those settings are process-wide globals in Bullet: two worlds with different tablet sizes
//   must not step concurrently (the drumsim CLI runs backends one after another).
#pragma once
#include <memory>
#include <vector>

#include <btBulletDynamicsCommon.h>

#include "backends/bullet/drum_geometry.h"
#include "core/model.h"

namespace drumsim::bullet {

// Split impulse takes over for penetrations deeper than this [m].
inline constexpr double kSplitImpulseThreshold = -1e-6;
// Broadphase margin and contact breaking threshold, as a fraction of the smallest radius.
inline constexpr double kMarginFraction = 0.1;

// The deepest overlap found by one collision pass, relative to the smaller radius.
struct OverlapReport {
  double ratio = 0;
  int tablet_i = -1, tablet_j = -1;  // j = -1: a wall
};

class World {
 public:
  World(const Model& model, const State& state, const BulletDef& def);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // One internal step of length h [s].
  void step(double h);
  // Deepest overlap among the contacts of the last step.
  OverlapReport last_overlap() const;
  // Writes positions, velocities, angular velocities and orientations of the tablets.
  void read_tablets(State& s) const;
  double time() const { return time_; }

 private:
  static void pre_tick(btDynamicsWorld* world, btScalar h);
  void add_tablets(const Model& model, const State& state, const BulletDef& def);
  void add_walls(const Model& model, const BulletDef& def);
  btRigidBody* add_static(btCollisionShape* shape, const btTransform& tr, double mu, double e,
                          double rolling);

  // Bullet's machinery, in construction order (destroyed in reverse).
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;

  std::vector<std::unique_ptr<btCollisionShape>> shapes_;  // sphere shapes, planes
  DrumShapes drum_shapes_;
  std::vector<std::unique_ptr<btRigidBody>> tablets_;  // index = tablet index
  std::vector<std::unique_ptr<btRigidBody>> walls_;    // drum, end walls, planes
  std::vector<double> radius_;                         // (n) [m]
  btRigidBody* drum_ = nullptr;
  double omega_ = 0;  // drum angular speed about +z [rad/s]
  double time_ = 0;   // Bullet's simulated time since init [s]
};

}  // namespace drumsim::bullet
