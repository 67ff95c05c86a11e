#include "backends/bullet/bullet_world.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

namespace drumsim::bullet {
namespace {

// User index of a wall body; tablets carry their tablet index (>= 0).
constexpr int kWallIndex = -1;

bool is_wall(const btCollisionObject* o) { return o->getUserIndex() < 0; }

// Pair values: tablet-wall takes the wall's value (the scene's [material.wall] e and mu),
// tablet-tablet the geometric mean, which for one tablet material is that material's value.
btScalar combine_restitution(const btCollisionObject* a, const btCollisionObject* b) {
  if (is_wall(a)) return a->getRestitution();
  if (is_wall(b)) return b->getRestitution();
  return btSqrt(a->getRestitution() * b->getRestitution());
}
btScalar combine_friction(const btCollisionObject* a, const btCollisionObject* b) {
  if (is_wall(a)) return a->getFriction();
  if (is_wall(b)) return b->getFriction();
  return btSqrt(a->getFriction() * b->getFriction());
}
btScalar combine_rolling_friction(const btCollisionObject* a, const btCollisionObject* b) {
  return std::max(a->getRollingFriction(), b->getRollingFriction());
}

btVector3 to_bt(const Vec3& v) { return btVector3(v.x, v.y, v.z); }

// The discrete world, with impacts through speculative contacts made exact. Bullet solves a
// contact `gap` apart for the separation speed e v - gap / h: for gap < (1 + e) v h it brakes
// the tablet short of the wall and the bounce is lost. So before each solve: a contact whose
// gap closes within this step is solved as touching (bounce e v now); one that stays open this
// step gets no restitution, only the speculative limit (close at most the gap).
class SpeculativeRestitutionWorld final : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;

  void solveConstraints(btContactSolverInfo& info) override {
    close_impacting_gaps(info.m_timeStep);
    btDiscreteDynamicsWorld::solveConstraints(info);
  }

 private:
  void close_impacting_gaps(double h) {
    btDispatcher* d = getDispatcher();
    const int manifolds = d->getNumManifolds();
    for (int k = 0; k < manifolds; ++k) {
      btPersistentManifold* mf = d->getManifoldByIndexInternal(k);
      const btRigidBody* a = btRigidBody::upcast(mf->getBody0());
      const btRigidBody* b = btRigidBody::upcast(mf->getBody1());
      for (int c = 0; c < mf->getNumContacts(); ++c) {
        btManifoldPoint& cp = mf->getContactPoint(c);
        const double gap = cp.getDistance();
        cp.m_combinedRestitution = combine_restitution(a, b);
        if (gap <= 0) continue;
        const btVector3 va =
            a->getVelocityInLocalPoint(cp.getPositionWorldOnA() - a->getCenterOfMassPosition());
        const btVector3 vb =
            b->getVelocityInLocalPoint(cp.getPositionWorldOnB() - b->getCenterOfMassPosition());
        const double approach = -cp.m_normalWorldOnB.dot(va - vb);  // > 0 closing
        if (approach * h >= gap)
          cp.setDistance(0);
        else
          cp.m_combinedRestitution = 0;
      }
    }
  }
};

}  // namespace

World::World(const Model& model, const State& state, const BulletDef& def)
    : radius_(model.radius.begin(), model.radius.end()), omega_(model.omega) {
  // Process-wide Bullet settings sized for millimetre tablets (see the header's notes).
  const double r = model.n > 0 ? model.r_min : 1e-3;
  gDbvtMargin = kMarginFraction * r;
  gContactBreakingThreshold = kMarginFraction * r;
  gCalculateCombinedRestitutionCallback = &combine_restitution;
  gCalculateCombinedFrictionCallback = &combine_friction;
  gCalculateCombinedRollingFrictionCallback = &combine_rolling_friction;

  // World: default collision configuration, dynamic AABB tree broadphase, sequential impulses.
  config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
  // Absolute breaking threshold (the relative one scales with the drum's size).
  dispatcher_->setDispatcherFlags(
      dispatcher_->getDispatcherFlags() &
      ~btCollisionDispatcher::CD_USE_RELATIVE_CONTACT_BREAKING_THRESHOLD);
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<SpeculativeRestitutionWorld>(dispatcher_.get(), broadphase_.get(),
                                                         solver_.get(), config_.get());
  world_->setGravity(to_bt(model.gravity));

  // Solver: the scene's iterations; restitution for every impact faster than k |g| dt; split
  // impulse.
  btContactSolverInfo& info = world_->getSolverInfo();
  info.m_numIterations = def.solver_iterations;
  info.m_splitImpulse = def.split_impulse ? 1 : 0;
  info.m_splitImpulsePenetrationThreshold = kSplitImpulseThreshold;
  info.m_restitutionVelocityThreshold =
      def.restitution_threshold_steps * norm(model.gravity) * def.dt;
  world_->setInternalTickCallback(&World::pre_tick, this, /*isPreTick=*/true);

  add_walls(model, def);
  add_tablets(model, state, def);
}

World::~World() {
  for (auto& b : tablets_) world_->removeRigidBody(b.get());
  for (auto& b : walls_) world_->removeRigidBody(b.get());
}

void World::add_tablets(const Model& model, const State& state, const BulletDef& def) {
  // One sphere shape per distinct radius (its margin is the radius: no rounding error).
  std::map<double, btSphereShape*> spheres;
  tablets_.reserve(model.n);
  for (int i = 0; i < model.n; ++i) {
    const double r = model.radius[i];
    btSphereShape*& shape = spheres[r];
    if (!shape) {
      auto owned = std::make_unique<btSphereShape>(r);
      shape = owned.get();
      shapes_.push_back(std::move(owned));
    }
    btVector3 inertia;
    shape->calculateLocalInertia(model.mass[i], inertia);  // (2/5) m r^2, as the Model
    btRigidBody::btRigidBodyConstructionInfo ci(model.mass[i], nullptr, shape, inertia);
    ci.m_friction = model.tablet_tablet.mu;
    ci.m_restitution = model.tablet_tablet.restitution;
    ci.m_rollingFriction = def.rolling_friction;
    ci.m_linearDamping = ci.m_angularDamping = 0;
    const double* q = &state.quat[4 * i];  // (w, x, y, z)
    ci.m_startWorldTransform.setRotation(btQuaternion(q[1], q[2], q[3], q[0]));
    ci.m_startWorldTransform.setOrigin(to_bt(state.position(i)));
    auto body = std::make_unique<btRigidBody>(ci);
    body->setLinearVelocity(to_bt(state.velocity(i)));
    body->setAngularVelocity(to_bt(Vec3::load(&state.omega[3 * i])));
    body->setActivationState(DISABLE_DEACTIVATION);
    body->setUserIndex(i);
    world_->addRigidBody(body.get());
    tablets_.push_back(std::move(body));
  }
}

btRigidBody* World::add_static(btCollisionShape* shape, const btTransform& tr, double mu,
                               double e, double rolling) {
  btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, shape);
  ci.m_startWorldTransform = tr;
  ci.m_friction = mu;
  ci.m_restitution = e;
  ci.m_rollingFriction = rolling;
  auto body = std::make_unique<btRigidBody>(ci);
  body->setUserIndex(kWallIndex);
  btRigidBody* raw = body.get();
  walls_.push_back(std::move(body));
  return raw;
}

void World::add_walls(const Model& model, const BulletDef& def) {
  const double mu = model.tablet_wall.mu, e = model.tablet_wall.restitution;
  const double rolling = def.rolling_friction;
  btTransform identity;
  identity.setIdentity();
  auto add_plane = [&](const Vec3& normal, const Vec3& point) {
    auto plane = std::make_unique<btStaticPlaneShape>(to_bt(normal), dot(normal, point));
    world_->addRigidBody(add_static(plane.get(), identity, mu, e, rolling));
    shapes_.push_back(std::move(plane));
  };

  if (model.drum_enabled) {
    // The drum: kinematic (mass 0, no motion state), driven in pre_tick. Its end plates turn
    // with it when the scene says so; stationary end walls are static planes.
    const bool turning_ends = model.end_walls == EndWalls::kRotating;
    drum_shapes_ = make_drum_shapes(model, def.drum_shape, def.wall_segments, turning_ends);
    drum_ = add_static(drum_shapes_.shape, identity, mu, e, rolling);
    drum_->setCollisionFlags(drum_->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    drum_->setActivationState(DISABLE_DEACTIVATION);
    world_->addRigidBody(drum_);
    if (model.end_walls == EndWalls::kStationary) {
      const double h = model.drum_half_length;
      add_plane({0, 0, 1}, {0, 0, -h});
      add_plane({0, 0, -1}, {0, 0, h});
    }
  }
  for (const PlaneDef& p : model.planes) add_plane(p.normal, p.point);
}

void World::pre_tick(btDynamicsWorld* world, btScalar) {
  World* self = static_cast<World*>(world->getWorldUserInfo());
  if (!self->drum_) return;
  // Pose at the start of this step, velocity for the whole step.
  const double angle = std::fmod(self->omega_ * self->time_, 2 * std::numbers::pi);
  btTransform tr;
  tr.setIdentity();
  tr.setRotation(btQuaternion(btVector3(0, 0, 1), angle));
  self->drum_->setWorldTransform(tr);
  self->drum_->setInterpolationWorldTransform(tr);
  self->drum_->setLinearVelocity(btVector3(0, 0, 0));
  self->drum_->setAngularVelocity(btVector3(0, 0, self->omega_));
  self->drum_->setInterpolationLinearVelocity(btVector3(0, 0, 0));
  self->drum_->setInterpolationAngularVelocity(btVector3(0, 0, self->omega_));
}

void World::step(double h) {
  // maxSubSteps = 0: exactly one internal step of length h, no interpolation.
  world_->stepSimulation(h, 0, h);
  time_ += h;
}

OverlapReport World::last_overlap() const {
  OverlapReport worst;
  const int manifolds = dispatcher_->getNumManifolds();
  for (int k = 0; k < manifolds; ++k) {
    const btPersistentManifold* mf = dispatcher_->getManifoldByIndexInternal(k);
    const int a = mf->getBody0()->getUserIndex(), b = mf->getBody1()->getUserIndex();
    const double r = a >= 0 && b >= 0 ? std::min(radius_[a], radius_[b])
                                      : radius_[std::max(a, b)];
    for (int c = 0; c < mf->getNumContacts(); ++c) {
      const double ratio = -mf->getContactPoint(c).getDistance() / r;
      if (ratio <= worst.ratio) continue;
      worst.ratio = ratio;
      worst.tablet_i = std::max(a, b);
      worst.tablet_j = a >= 0 && b >= 0 ? std::min(a, b) : -1;
    }
  }
  return worst;
}

void World::read_tablets(State& s) const {
  for (int i = 0; i < static_cast<int>(tablets_.size()); ++i) {
    const btRigidBody& b = *tablets_[i];
    const btTransform& tr = b.getWorldTransform();
    const btVector3& x = tr.getOrigin();
    const btVector3& v = b.getLinearVelocity();
    const btVector3& w = b.getAngularVelocity();
    const btQuaternion q = tr.getRotation();
    for (int d = 0; d < 3; ++d) {
      s.pos[3 * i + d] = x[d];
      s.vel[3 * i + d] = v[d];
      s.omega[3 * i + d] = w[d];
    }
    s.quat[4 * i] = q.getW();
    s.quat[4 * i + 1] = q.getX();
    s.quat[4 * i + 2] = q.getY();
    s.quat[4 * i + 3] = q.getZ();
  }
}

}  // namespace drumsim::bullet
