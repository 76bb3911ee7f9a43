// A task's read-only description: sizes, layouts, the arena, the field that
// breaks its symmetry, its agents' anchors. Plain data, without the physics:
// what sizes or checks data (the replay, the learners' batch checks) needs
// this and not the World (sim/task.h has the rules that step one).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "proto/common.pb.h"
#include "sim/world_options.h"
#include "symmetry/layout.h"

namespace pse::sim {

// Which field breaks rotation symmetry as `level` grows (DESIGN.md §1).
enum class SymmetryBreaking {
  kTerrain,     // Perlin heightfield, height ∝ level.
  kForceNoise,  // Gaussian force per robot, mean = variance = level, mean along +x.
};

struct TaskSpec {
  proto::Task task = proto::TASK_UNSPECIFIED;
  std::string name;
  int num_agents = 0;   // Learning robots: bodies 0..N−1.
  int num_robots = 0;   // All robots that fields push (agents + scripted ones).
  int obs_dim = 0;
  int state_dim = 0;
  symmetry::Layout obs_layout;     // One agent's observation (agents = 0).
  symmetry::Layout state_layout;   // The global state.
  symmetry::Layout points_layout;  // Task points kept in the saved state.
  symmetry::ActionLayout action;
  int episode_length = 25;
  WorldOptions world;              // Planarity, control step, sub-steps (no ground yet).
  double arena_half_size = 1.0;    // m; the arena centre is the origin.
  double robot_radius = 0.05;
  SymmetryBreaking breaking = SymmetryBreaking::kForceNoise;
  double noise_force_scale = 1.0;  // N per unit of level (force noise).
  double terrain_height_per_level = 0.0;  // m per unit of level (terrain).
  double terrain_feature_size = 0.3;      // m, Perlin lattice spacing.
  double collision_margin = 0.005;        // m; closer than r_i + r_j + margin counts as contact.
  double risky_gap = 0.0;  // m between robot surfaces counted as a risky state; 0: the task defines none.
  bool state_has_episode_progress = false;  // The state's last slot is t / T (tasks/episode_progress.h).
  // Agents with fixed roles: where agent i's episodes start (formation change's
  // slots; its goal is the opposite one). A symmetric copy of the global state
  // must relabel agents so that block i again holds the agent at anchor i, or
  // the critic sees states that never occur. Empty: agents are interchangeable.
  std::vector<Eigen::Vector2d> agent_anchors;
  // Grid worlds (wildlife): no bodies; the whole state is the task points,
  // integer cells centred on the grid's middle cell, and the task steps them
  // itself (Task::GridStep). `grid_size` cells per side.
  bool grid_world = false;
  int grid_size = 0;
};

}  // namespace pse::sim
