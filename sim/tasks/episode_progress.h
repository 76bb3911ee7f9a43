// A task whose global state also carries the episode's progress t / T.
//
// A time-limited return is not a function of a state that lacks the time
// left, so a critic without it must average over it. The wrapper appends one
// scalar slot (rotations leave it alone) to the wrapped task's state layout;
// Env::State writes its value, since only the Env knows the step. Chosen per
// run by `env.state_episode_progress` (docs/learning_experiments.md §3).
#pragma once

#include <memory>

#include "sim/task.h"

namespace pse::sim {

class EpisodeProgressTask final : public Task {
 public:
  explicit EpisodeProgressTask(std::shared_ptr<const Task> inner);

  const TaskSpec& spec() const override { return spec_; }
  void Build(World& world) const override { inner_->Build(world); }
  void Reset(World& world, TaskPoints& points, std::mt19937_64& rng) const override {
    inner_->Reset(world, points, rng);
  }
  void ApplyActions(World& world, const TaskPoints& points, const Eigen::MatrixXf& actions) const override {
    inner_->ApplyActions(world, points, actions);
  }
  void AfterPhysics(World& world) const override { inner_->AfterPhysics(world); }
  void Observe(const World& world, const TaskPoints& points, Eigen::MatrixXf* obs) const override {
    inner_->Observe(world, points, obs);
  }
  // The inner state, then 0 in the progress slot (Env::State fills it).
  void State(const World& world, const TaskPoints& points, Eigen::VectorXf* state) const override;
  bool Rewards(const World& world, const TaskPoints& points, const std::vector<Eigen::Vector2d>& before,
               Eigen::VectorXf* rewards, StepInfo* info) const override {
    return inner_->Rewards(world, points, before, rewards, info);
  }
  Eigen::MatrixXf ScriptedActions(const World& world, const TaskPoints& points) const override {
    return inner_->ScriptedActions(world, points);
  }
  Eigen::MatrixXf DemonstrationActions(const World& world, const TaskPoints& points) const override {
    return inner_->DemonstrationActions(world, points);
  }
  bool GridStep(TaskPoints& points, const Eigen::MatrixXf& actions, double level, std::mt19937_64& rng,
                const symmetry::GroupElement* carrier, Eigen::VectorXf* rewards, StepInfo* info) const override {
    return inner_->GridStep(points, actions, level, rng, carrier, rewards, info);
  }
  void CheckPoints(const TaskPoints& points) const override { inner_->CheckPoints(points); }

 private:
  std::shared_ptr<const Task> inner_;
  TaskSpec spec_;
};

}  // namespace pse::sim
