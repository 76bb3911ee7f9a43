// One Bullet physics world: the robots, obstacles, walls and ground of one
// environment instance. The only part of pse that includes Bullet headers.
//
// Determinism: every control step starts from canonical collision caches
// (no overlapping pairs, no contact manifolds, no warm starting) and a simple
// broadphase whose pair order depends only on body order, so a state restored
// into a fresh World steps bit-identically to the World it was saved from.
// Thread-compatible: one thread per World; many Worlds per process.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <vector>

#include "sim/world_options.h"

namespace pse::sim {

struct BodyOptions {
  enum class Shape { kSphere, kBox };
  Shape shape = Shape::kSphere;
  double radius = 0.05;                         // Sphere.
  Eigen::Vector3d half_extents{0.05, 0.05, 0.05};  // Box.
  double mass = 1.0;                            // 0 = static.
  Eigen::Vector3d position{0, 0, 0};
  double friction = 0.5;
  double restitution = 0.0;
  double linear_damping = 0.0;                  // Bullet's per-second damping.
  bool yaw_only = true;                         // Dynamic bodies turn about z only.
  bool collides = true;                         // false: a marker with no contacts.
};

// A body's full dynamic state as Bullet holds it (18 scalars, see sim_state.proto).
struct BodyState {
  float values[18];
};

class World {
 public:
  explicit World(const WorldOptions& options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Adds a body; returns its index (creation order).
  int AddBody(const BodyOptions& body);
  int num_bodies() const;

  // A static vertical wall plane {p : normal·p = −offset}, i.e. at distance
  // `offset` from the centre, facing along `normal` (unit, xy). Walls are not
  // bodies: they have no index and no saved state.
  void AddWall(const Eigen::Vector2d& normal, double offset);

  // Force (N, world frame, xy) and yaw torque held for the whole next Step().
  void SetForce(int body, const Eigen::Vector2d& force);
  void AddForce(int body, const Eigen::Vector2d& force);
  void SetYawTorque(int body, double torque);

  // One control step: canonical caches, then `substeps` physics steps with the
  // held forces; forces are then cleared.
  void Step();
  // The same physics steps without cache canonicalisation: the raw-Bullet
  // baseline of `pse bench sim`.
  void StepPhysicsOnly();

  Eigen::Vector3d Position(int body) const;
  Eigen::Vector2d Position2(int body) const;
  Eigen::Vector2d Velocity2(int body) const;
  Eigen::Vector2d Heading(int body) const;  // Body x-axis in the world xy plane, unit.
  double YawRate(int body) const;
  double Mass(int body) const;

  // Teleports a body (episode resets only) with zero velocity and heading angle `yaw`.
  void Place(int body, const Eigen::Vector3d& position, double yaw);
  // Caps a body's planar speed.
  void LimitSpeed(int body, double max_speed);

  BodyState GetState(int body) const;
  void SetState(int body, const BodyState& state);

  // When profiling, the time spent inside Bullet's sub-steps is summed (the
  // benchmark's raw-physics baseline on the very same trajectory).
  void set_profiling(bool on) { profiling_ = on; }
  double physics_seconds() const { return physics_seconds_; }
  void reset_physics_seconds() { physics_seconds_ = 0; }

  // Ground height at (x, y) (0 without a heightfield).
  double GroundHeight(double x, double y) const;

 private:
  struct Impl;
  void CanonicalizeCaches();
  void PhysicsSubsteps();
  std::unique_ptr<Impl> impl_;
  bool profiling_ = false;
  double physics_seconds_ = 0;
};

}  // namespace pse::sim
