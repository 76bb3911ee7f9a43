// How a World is built: planarity, gravity, the control step and its
// sub-steps, and the ground. Plain data, without the physics, so that what
// only describes a task (sim/task_spec.h) needs no World.
#pragma once

#include <vector>

namespace pse::sim {

struct GroundOptions {
  enum class Kind { kNone, kPlane, kHeightfield };
  Kind kind = Kind::kNone;
  double friction = 0.0;
  // Heightfield: a square grid of heights (row-major, `grid`×`grid`) covering
  // [−half_size, half_size]² around the arena centre.
  int grid = 0;
  double half_size = 1.0;
  std::vector<float> heights;
};

struct WorldOptions {
  bool planar = true;        // No gravity, bodies move in the z = 0 plane only.
  double gravity = 9.81;     // m/s², when not planar.
  double control_dt = 0.1;   // s per Step().
  int substeps = 6;          // Physics sub-steps per Step().
  GroundOptions ground;
};

}  // namespace pse::sim
