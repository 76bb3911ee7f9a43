// One multi-agent environment instance: a Bullet world stepped by a task,
// with the symmetry-breaking fields of its level; or a grid world (wildlife),
// whose task steps its cells itself and whose World stays empty.
//
//   auto env = MakeEnv(proto::NAVIGATION, EnvOptions{.level = 2});
//   env->Reset(seed);
//   StepResult r = env->Step(actions);   // actions: num_agents × action.dim
//
// Exact save/restore: Save() captures bodies, task points, the episode step and
// the random stream; Restore() into any Env of the same task and options steps
// bit-identically. Thread-compatible: one thread per Env.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "proto/sim_state.pb.h"
#include "sim/env_options.h"
#include "sim/task.h"
#include "symmetry/group.h"

namespace pse::sim {

struct StepResult {
  Eigen::VectorXf rewards;  // Per agent.
  bool done = false;        // Time limit or task end; call Reset next.
  bool terminal = false;    // Ended for a task reason (value targets do not bootstrap); false at the time limit.
  StepInfo info;
};

class Env {
 public:
  Env(std::shared_ptr<const Task> task, const EnvOptions& options);

  const TaskSpec& spec() const { return task_->spec(); }
  const EnvOptions& options() const { return options_; }
  int episode_length() const { return episode_length_; }
  int episode_step() const { return step_; }

  void Reset(uint64_t seed);
  // Throws pse::Error for actions of the wrong shape, NaN or out-of-range indices.
  StepResult Step(const Eigen::MatrixXf& actions);

  void Observe(Eigen::MatrixXf* obs) const;  // num_agents × obs_dim.
  Eigen::MatrixXf Observations() const;
  void State(Eigen::VectorXf* state) const;  // state_dim.
  Eigen::VectorXf State() const;

  // The dynamic state the symmetry degree is measured on: every robot's
  // position (relative to the arena centre) and velocity, agents first, laid
  // out as dynamic_layout(). Static task points (goals, landmarks) are left
  // out: they are transformed exactly and would only dilute D. Grid worlds:
  // the cells (the task points).
  Eigen::VectorXf DynamicState() const;
  const symmetry::Layout& dynamic_layout() const { return dynamic_layout_; }

  // A saved state continues bit-identically, random stream and all. A paired
  // rollout reseeds both of its sides, so the states recorded for it leave the
  // stream out (kOmit): its text form is 2.5 KB of mt19937_64 words, ≈ 90 %
  // of a state's bytes and of the time to save or restore one.
  enum class RandomStream { kKeep, kOmit };
  proto::SimStateData Save(RandomStream stream = RandomStream::kKeep) const;
  // Throws pse::Error if the state does not fit this task or was saved
  // without its random stream.
  void Restore(const proto::SimStateData& state);
  // Restore, but with the random stream seeded afresh (the saved one, if any,
  // is not read): what a paired rollout's sides need.
  void RestoreReseeded(const proto::SimStateData& state, uint64_t noise_seed);
  // Gives the random stream a new seed, keeping everything else (paired
  // rollouts use independent noise on their two sides).
  void ReseedNoise(uint64_t seed) { rng_.seed(seed); }
  // Common random numbers for a paired rollout: while `g` is set, robot σ(i)
  // takes robot i's standard-normal noise draw carried through g, so with the
  // twin's seed this env sees the twin's noise transformed and only the
  // noise's bias (a property of the world, not of the draw) stays untransformed.
  // Grid worlds (wildlife): the poacher's random move is mapped through g,
  // drone σ(i) takes drone i's slip draw, and the slip's +x stays.
  // nullptr restores independent draws. `g` must outlive its use.
  void CarryNoiseThrough(const symmetry::GroupElement* g) { noise_carrier_ = g; }

  // The task's hand-written policy at the current state.
  Eigen::MatrixXf ScriptedActions() const { return task_->ScriptedActions(*world_, points_); }
  // What a warm start imitates here (Task::DemonstrationActions).
  Eigen::MatrixXf DemonstrationActions() const { return task_->DemonstrationActions(*world_, points_); }
  const TaskPoints& points() const { return points_; }

  // Uniformly random joint actions (for random-policy rollouts).
  Eigen::MatrixXf RandomActions(std::mt19937_64& rng) const;

  // Raw physics for the benchmark baseline: the same sub-steps, nothing else.
  void StepPhysicsOnly() { world_->StepPhysicsOnly(); }
  const World& world() const { return *world_; }
  World& mutable_world() { return *world_; }

 private:
  void ApplyFields();
  void RestoreAllButStream(const proto::SimStateData& state);
  Eigen::Vector2d NoiseDraw(int robot) const;  // This step's standard-normal draw for `robot`.

  std::shared_ptr<const Task> task_;
  EnvOptions options_;
  int episode_length_;
  std::unique_ptr<World> world_;
  TaskPoints points_;
  std::mt19937_64 rng_;
  int step_ = 0;
  std::vector<Eigen::Vector2d> before_;       // Reused per step.
  std::vector<Eigen::Vector2d> noise_draws_;  // Standard normal, per robot; reused per step.
  const symmetry::GroupElement* noise_carrier_ = nullptr;
  symmetry::Layout dynamic_layout_;
};

}  // namespace pse::sim
