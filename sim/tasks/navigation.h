// Cooperative navigation (MPE simple_spread) as Bullet rigid bodies: N robots
// must cover N landmarks without colliding. The smallest complete task: read
// it to see how a task declares its spec and layouts.
#pragma once

#include "sim/task.h"

namespace pse::sim {

struct NavigationOptions {
  bool mpe_self_collision = true;  // Each agent "collides with itself" once per step (MPE quirk).
};

class NavigationTask : public Task {
 public:
  explicit NavigationTask(const NavigationOptions& options = {}, int agents = 3);

  // The spec alone, without a world (navigation_spec.cc: no physics linked).
  static TaskSpec MakeSpec(int agents = 3);
  static constexpr double kAgentRadius = 0.15;  // MPE agent size.

  const TaskSpec& spec() const override { return spec_; }
  void Build(World& world) const override;
  void Reset(World& world, TaskPoints& points, std::mt19937_64& rng) const override;
  void ApplyActions(World& world, const TaskPoints& points, const Eigen::MatrixXf& actions) const override;
  void Observe(const World& world, const TaskPoints& points, Eigen::MatrixXf* obs) const override;
  void State(const World& world, const TaskPoints& points, Eigen::VectorXf* state) const override;
  bool Rewards(const World& world, const TaskPoints& points, const std::vector<Eigen::Vector2d>& before,
               Eigen::VectorXf* rewards, StepInfo* info) const override;
  Eigen::MatrixXf ScriptedActions(const World& world, const TaskPoints& points) const override;

 private:
  TaskSpec spec_;
  NavigationOptions options_;
};

}  // namespace pse::sim
