// Predator-prey (MPE simple_tag): 3 learning predators chase 1 scripted prey
// that flees the nearest predator, among 2 round obstacles, inside walls.
#pragma once

#include "sim/task.h"

namespace pse::sim {

class PredatorPreyTask : public Task {
 public:
  PredatorPreyTask();

  // The spec alone, without a world (predator_prey_spec.cc: no physics linked).
  static TaskSpec MakeSpec();
  // MPE simple_tag's sizes.
  static constexpr int kPredators = 3;
  static constexpr int kObstacles = 2;
  static constexpr double kPredatorRadius = 0.075;
  // Walls keep the fleeing prey in play (MPE has none; it penalises the prey instead).
  static constexpr double kWallAt = 1.3;

  const TaskSpec& spec() const override { return spec_; }
  void Build(World& world) const override;
  void Reset(World& world, TaskPoints& points, std::mt19937_64& rng) const override;
  void ApplyActions(World& world, const TaskPoints& points, const Eigen::MatrixXf& actions) const override;
  void AfterPhysics(World& world) const override;
  void Observe(const World& world, const TaskPoints& points, Eigen::MatrixXf* obs) const override;
  void State(const World& world, const TaskPoints& points, Eigen::VectorXf* state) const override;
  bool Rewards(const World& world, const TaskPoints& points, const std::vector<Eigen::Vector2d>& before,
               Eigen::VectorXf* rewards, StepInfo* info) const override;
  Eigen::MatrixXf ScriptedActions(const World& world, const TaskPoints& points) const override;

 private:
  int prey() const { return spec_.num_agents; }            // Body index of the prey.
  int obstacle(int j) const { return spec_.num_robots + j; }  // Body index of obstacle j.
  TaskSpec spec_;
};

}  // namespace pse::sim
