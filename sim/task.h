// What makes a task: its read-only spec and the stateless rules that turn a
// World into observations, rewards and episodes.
//
// A Task is shared, const and thread-safe; each Env owns the mutable World,
// task points and random stream it passes in (MuJoCo's model/data split).
// Adding a task: write a spec with layouts, Build/Reset/ApplyActions/Observe/
// State/Rewards, and register it in make_env.cc; navigation.cc is the
// smallest complete example.
#pragma once

#include <Eigen/Core>

#include <random>
#include <string>
#include <vector>

#include "proto/common.pb.h"
#include "sim/world.h"
#include "symmetry/group.h"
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

// Per-episode positions that are not bodies (goals, landmarks), laid out as
// spec.points_layout.
using TaskPoints = Eigen::VectorXd;

// What a step produced, beyond the next observations.
struct StepInfo {
  double team_reward = 0;   // The task's reported per-step return (DESIGN.md §1 scale).
  int collisions = 0;       // Robot–robot contacts this step.
  int risky_pairs = 0;      // Robot pairs closer than spec.risky_gap (tasks that define one).
  bool success = false;     // Task solved (formation change: all at goals).
};

class Task {
 public:
  virtual ~Task() = default;
  virtual const TaskSpec& spec() const = 0;

  // Adds the bodies to an empty world: the num_robots robots first.
  virtual void Build(World& world) const = 0;
  // Starts an episode: places bodies, fills `points`.
  virtual void Reset(World& world, TaskPoints& points, std::mt19937_64& rng) const = 0;
  // Converts joint actions (num_agents × action.dim) into forces and torques,
  // and drives scripted robots.
  virtual void ApplyActions(World& world, const TaskPoints& points, const Eigen::MatrixXf& actions) const = 0;
  // Called after physics; e.g. MPE speed caps.
  virtual void AfterPhysics(World&) const {}
  // Per-agent observations, num_agents × obs_dim.
  virtual void Observe(const World& world, const TaskPoints& points, Eigen::MatrixXf* obs) const = 0;
  // The global state, state_dim values, positions relative to the arena centre.
  virtual void State(const World& world, const TaskPoints& points, Eigen::VectorXf* state) const = 0;
  // Per-agent rewards of the step that moved robots from `before` (robot xy
  // positions) to the current world; fills `info`; returns true if the episode
  // ended for a task reason (the time limit is the Env's).
  virtual bool Rewards(const World& world, const TaskPoints& points, const std::vector<Eigen::Vector2d>& before,
                       Eigen::VectorXf* rewards, StepInfo* info) const = 0;
  // A simple hand-written policy (go to your goal / landmark / the prey): a
  // sanity baseline for tests and what `pse render` draws by default.
  virtual Eigen::MatrixXf ScriptedActions(const World& world, const TaskPoints& points) const = 0;

  // Grid worlds only (spec.grid_world): one step of the points, in place of
  // ApplyActions, physics and Rewards, which the Env then never calls.
  // `level` is the Env's; with `carrier` set (a paired rollout's twin) every
  // random draw is the twin's carried through it, as Env::CarryNoiseThrough
  // says. Returns true if the episode ended for a task reason.
  virtual bool GridStep(TaskPoints& points, const Eigen::MatrixXf& actions, double level, std::mt19937_64& rng,
                        const symmetry::GroupElement* carrier, Eigen::VectorXf* rewards, StepInfo* info) const;
  // Throws pse::Error if restored points cannot be this task's (grid worlds:
  // cells off the grid). Env::Restore has already refused non-finite ones.
  virtual void CheckPoints(const TaskPoints&) const {}
};

}  // namespace pse::sim
