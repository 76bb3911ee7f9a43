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
#include "sim/task_spec.h"
#include "sim/world.h"
#include "symmetry/group.h"
#include "symmetry/layout.h"

namespace pse::sim {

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
  // What a warm start imitates (mappo.warm_start): a hand-written policy
  // worth learning from. ScriptedActions unless the task has a better one
  // (formation change: its roundabout, which no robot pair ever touches in).
  virtual Eigen::MatrixXf DemonstrationActions(const World& world, const TaskPoints& points) const {
    return ScriptedActions(world, points);
  }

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
