#include "sim/world.h"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"

namespace pse::sim {

struct World::Impl {
  WorldOptions options;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btSimpleBroadphase broadphase{/*maxProxies=*/512};
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};

  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<btVector3> forces;
  std::vector<double> torques;
  std::vector<float> heights;  // Must outlive the heightfield shape.
  std::vector<std::unique_ptr<btRigidBody>> walls;
  std::unique_ptr<btRigidBody> ground;
  std::unique_ptr<btCollisionShape> ground_shape;

  btRigidBody& body(int i) {
    if (i < 0 || i >= static_cast<int>(bodies.size())) throw Error("sim: no body " + std::to_string(i));
    return *bodies[static_cast<size_t>(i)];
  }
  const btRigidBody& body(int i) const { return const_cast<Impl*>(this)->body(i); }
};

World::World(const WorldOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  btDiscreteDynamicsWorld& w = impl_->world;
  w.setGravity(options.planar ? btVector3(0, 0, 0) : btVector3(0, 0, btScalar(-options.gravity)));
  // Warm starting carries impulses between steps; without it a restored state
  // behaves exactly like the original.
  w.getSolverInfo().m_solverMode &= ~SOLVER_USE_WARMSTARTING;
  const GroundOptions& g = options.ground;
  if (g.kind == GroundOptions::Kind::kPlane) {
    impl_->ground_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0);
    impl_->ground = std::make_unique<btRigidBody>(0, nullptr, impl_->ground_shape.get());
  } else if (g.kind == GroundOptions::Kind::kHeightfield) {
    if (g.grid < 2 || static_cast<int>(g.heights.size()) != g.grid * g.grid) {
      throw Error("sim: heightfield needs grid×grid heights");
    }
    impl_->heights = g.heights;
    const auto [lo, hi] = std::minmax_element(impl_->heights.begin(), impl_->heights.end());
    const float min_h = std::min(*lo, -1e-3f), max_h = std::max(*hi, 1e-3f);
    auto shape = std::make_unique<btHeightfieldTerrainShape>(g.grid, g.grid, impl_->heights.data(), min_h, max_h,
                                                             /*upAxis=*/2, /*flipQuadEdges=*/false);
    const btScalar cell = btScalar(2.0 * g.half_size / (g.grid - 1));
    shape->setLocalScaling(btVector3(cell, cell, 1));
    impl_->ground_shape = std::move(shape);
    btTransform at;
    at.setIdentity();
    at.setOrigin(btVector3(0, 0, (min_h + max_h) / 2));  // Bullet centres the height range.
    impl_->ground = std::make_unique<btRigidBody>(0, nullptr, impl_->ground_shape.get());
    impl_->ground->setWorldTransform(at);
  }
  if (impl_->ground) {
    impl_->ground->setFriction(btScalar(g.friction));
    w.addRigidBody(impl_->ground.get());
  }
}

World::~World() {
  for (auto& b : impl_->bodies) impl_->world.removeRigidBody(b.get());
  for (auto& w : impl_->walls) impl_->world.removeRigidBody(w.get());
  if (impl_->ground) impl_->world.removeRigidBody(impl_->ground.get());
}

int World::AddBody(const BodyOptions& o) {
  std::unique_ptr<btCollisionShape> shape;
  if (o.shape == BodyOptions::Shape::kSphere) {
    shape = std::make_unique<btSphereShape>(btScalar(o.radius));
  } else {
    shape = std::make_unique<btBoxShape>(btVector3(btScalar(o.half_extents.x()), btScalar(o.half_extents.y()),
                                                   btScalar(o.half_extents.z())));
  }
  btVector3 inertia(0, 0, 0);
  if (o.mass > 0) shape->calculateLocalInertia(btScalar(o.mass), inertia);
  btRigidBody::btRigidBodyConstructionInfo info(btScalar(o.mass), nullptr, shape.get(), inertia);
  info.m_friction = btScalar(o.friction);
  info.m_restitution = btScalar(o.restitution);
  info.m_linearDamping = btScalar(o.linear_damping);
  btTransform at;
  at.setIdentity();
  at.setOrigin(btVector3(btScalar(o.position.x()), btScalar(o.position.y()), btScalar(o.position.z())));
  info.m_startWorldTransform = at;
  auto body = std::make_unique<btRigidBody>(info);
  if (o.mass > 0) {
    body->setActivationState(DISABLE_DEACTIVATION);  // Sleeping would make state history-dependent.
    body->setLinearFactor(impl_->options.planar ? btVector3(1, 1, 0) : btVector3(1, 1, 1));
    body->setAngularFactor(o.yaw_only ? btVector3(0, 0, 1) : btVector3(1, 1, 1));
  }
  impl_->world.addRigidBody(body.get());
  impl_->shapes.push_back(std::move(shape));
  impl_->bodies.push_back(std::move(body));
  impl_->forces.emplace_back(0, 0, 0);
  impl_->torques.push_back(0);
  return static_cast<int>(impl_->bodies.size()) - 1;
}

void World::AddWall(const Eigen::Vector2d& normal, double offset) {
  auto shape = std::make_unique<btStaticPlaneShape>(btVector3(btScalar(normal.x()), btScalar(normal.y()), 0),
                                                    btScalar(-offset));
  auto wall = std::make_unique<btRigidBody>(0, nullptr, shape.get());
  wall->setFriction(0);
  impl_->world.addRigidBody(wall.get());
  impl_->shapes.push_back(std::move(shape));
  impl_->walls.push_back(std::move(wall));
}

int World::num_bodies() const { return static_cast<int>(impl_->bodies.size()); }

void World::SetForce(int i, const Eigen::Vector2d& f) {
  impl_->body(i);
  impl_->forces[static_cast<size_t>(i)] = btVector3(btScalar(f.x()), btScalar(f.y()), 0);
}

void World::AddForce(int i, const Eigen::Vector2d& f) {
  impl_->body(i);
  impl_->forces[static_cast<size_t>(i)] += btVector3(btScalar(f.x()), btScalar(f.y()), 0);
}

void World::SetYawTorque(int i, double torque) {
  impl_->body(i);
  impl_->torques[static_cast<size_t>(i)] = torque;
}

void World::CanonicalizeCaches() {
  btOverlappingPairCache* cache = impl_->broadphase.getOverlappingPairCache();
  btCollisionObjectArray& objects = impl_->world.getCollisionObjectArray();
  for (int i = 0; i < objects.size(); ++i) {
    cache->removeOverlappingPairsContainingProxy(objects[i]->getBroadphaseHandle(), &impl_->dispatcher);
  }
}

void World::PhysicsSubsteps() {
  const auto start = profiling_ ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point();
  const int n = impl_->options.substeps;
  const btScalar h = btScalar(impl_->options.control_dt / n);
  for (int s = 0; s < n; ++s) {
    for (size_t i = 0; i < impl_->bodies.size(); ++i) {
      btRigidBody& b = *impl_->bodies[i];
      if (b.getInvMass() == 0) continue;
      b.applyCentralForce(impl_->forces[i]);
      if (impl_->torques[i] != 0) b.applyTorque(btVector3(0, 0, btScalar(impl_->torques[i])));
    }
    // maxSubSteps = 0: exactly one step of h, no internal time accumulator.
    impl_->world.stepSimulation(h, 0, h);
  }
  for (auto& f : impl_->forces) f.setZero();
  std::fill(impl_->torques.begin(), impl_->torques.end(), 0.0);
  if (profiling_) physics_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void World::Step() {
  CanonicalizeCaches();
  PhysicsSubsteps();
}

void World::StepPhysicsOnly() { PhysicsSubsteps(); }

Eigen::Vector3d World::Position(int i) const {
  const btVector3& p = impl_->body(i).getWorldTransform().getOrigin();
  return {p.x(), p.y(), p.z()};
}

Eigen::Vector2d World::Position2(int i) const {
  const btVector3& p = impl_->body(i).getWorldTransform().getOrigin();
  return {p.x(), p.y()};
}

Eigen::Vector2d World::Velocity2(int i) const {
  const btVector3& v = impl_->body(i).getLinearVelocity();
  return {v.x(), v.y()};
}

Eigen::Vector2d World::Heading(int i) const {
  const btMatrix3x3& r = impl_->body(i).getWorldTransform().getBasis();
  Eigen::Vector2d h(r[0][0], r[1][0]);  // First column: the body x-axis.
  const double n = h.norm();
  return n > 0 ? Eigen::Vector2d(h / n) : Eigen::Vector2d(1, 0);
}

double World::YawRate(int i) const { return impl_->body(i).getAngularVelocity().z(); }

double World::Mass(int i) const {
  const btScalar inv = impl_->body(i).getInvMass();
  return inv > 0 ? 1.0 / inv : 0.0;
}

void World::Place(int i, const Eigen::Vector3d& position, double yaw) {
  btRigidBody& b = impl_->body(i);
  btTransform at;
  at.setIdentity();
  at.setOrigin(btVector3(btScalar(position.x()), btScalar(position.y()), btScalar(position.z())));
  at.getBasis().setEulerZYX(0, 0, btScalar(yaw));
  b.setWorldTransform(at);
  b.setInterpolationWorldTransform(at);
  b.setLinearVelocity(btVector3(0, 0, 0));
  b.setAngularVelocity(btVector3(0, 0, 0));
  b.setInterpolationLinearVelocity(btVector3(0, 0, 0));
  b.setInterpolationAngularVelocity(btVector3(0, 0, 0));
  b.clearForces();
  impl_->world.updateSingleAabb(&b);
}

void World::LimitSpeed(int i, double max_speed) {
  btRigidBody& b = impl_->body(i);
  btVector3 v = b.getLinearVelocity();
  const double speed = std::sqrt(double(v.x()) * v.x() + double(v.y()) * v.y());
  if (speed > max_speed) {
    const btScalar k = btScalar(max_speed / speed);
    b.setLinearVelocity(btVector3(v.x() * k, v.y() * k, v.z()));
  }
}

BodyState World::GetState(int i) const {
  const btRigidBody& b = impl_->body(i);
  BodyState s;
  const btTransform& t = b.getWorldTransform();
  float* v = s.values;
  for (int k = 0; k < 3; ++k) *v++ = t.getOrigin()[k];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) *v++ = t.getBasis()[r][c];
  for (int k = 0; k < 3; ++k) *v++ = b.getLinearVelocity()[k];
  for (int k = 0; k < 3; ++k) *v++ = b.getAngularVelocity()[k];
  return s;
}

void World::SetState(int i, const BodyState& s) {
  btRigidBody& b = impl_->body(i);
  const float* v = s.values;
  btTransform t;
  t.setOrigin(btVector3(v[0], v[1], v[2]));
  t.setBasis(btMatrix3x3(v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11]));
  b.setWorldTransform(t);
  b.setInterpolationWorldTransform(t);
  const btVector3 lin(v[12], v[13], v[14]), ang(v[15], v[16], v[17]);
  b.setLinearVelocity(lin);
  b.setAngularVelocity(ang);
  b.setInterpolationLinearVelocity(lin);
  b.setInterpolationAngularVelocity(ang);
  b.clearForces();
  impl_->world.updateSingleAabb(&b);
}

double World::GroundHeight(double x, double y) const {
  const GroundOptions& g = impl_->options.ground;
  if (g.kind != GroundOptions::Kind::kHeightfield) return 0.0;
  // Bilinear interpolation of the grid (Bullet triangulates, this is close enough
  // for placing robots above the terrain).
  const double u = std::clamp((x + g.half_size) / (2 * g.half_size) * (g.grid - 1), 0.0, double(g.grid - 1));
  const double w = std::clamp((y + g.half_size) / (2 * g.half_size) * (g.grid - 1), 0.0, double(g.grid - 1));
  const int i0 = std::min(static_cast<int>(u), g.grid - 2), j0 = std::min(static_cast<int>(w), g.grid - 2);
  const double fu = u - i0, fw = w - j0;
  auto h = [&](int i, int j) { return double(g.heights[static_cast<size_t>(j * g.grid + i)]); };
  return (1 - fu) * (1 - fw) * h(i0, j0) + fu * (1 - fw) * h(i0 + 1, j0) + (1 - fu) * fw * h(i0, j0 + 1) +
         fu * fw * h(i0 + 1, j0 + 1);
}

}  // namespace pse::sim
