// Formation change (the paper's headline task): e-puck-sized robots start in a
// square formation and drive, by wheel speeds, to the antipodal points, past
// obstacles placed C4-symmetrically; uneven terrain breaks the symmetry.
#pragma once

#include "sim/task.h"
#include "sim/tasks/formation_change_observer.h"
#include "sim/tasks/formation_change_options.h"

namespace pse::sim {

class FormationChangeTask : public Task {
 public:
  // `robots`: 8 in the paper; 16 and 32 for scaling benchmarks (a multiple of 8).
  // `discrete_wheels`: one action index per robot naming a pair of wheel speeds
  // on a 0.2 grid in [−1, 1]² (11 × 11 = 121 actions), for value-based learners.
  explicit FormationChangeTask(int robots = 8, bool discrete_wheels = false, FormationChangeOptions options = {});

  // The spec alone, without a world (formation_change_spec.cc: no physics
  // linked); `options` shape the observation. Throws pse::Error unless
  // `robots` is a multiple of 8 and 1 ≤ options.observed_robots < `robots`.
  static TaskSpec MakeSpec(int robots = 8, bool discrete_wheels = false, const FormationChangeOptions& options = {});
  static constexpr double kFormationHalf = 0.4;  // m, half side of the start square (arena_scale 1).
  static constexpr double kArenaHalf = 0.6;      // m, inner face of the walls (arena_scale 1).

  // Wheel speeds of a discrete action index.
  static Eigen::Vector2d WheelsOfAction(int action) {
    return {-1.0 + 0.2 * (action / kWheelLevels), -1.0 + 0.2 * (action % kWheelLevels)};
  }
  static constexpr int kWheelLevels = 11;

  const TaskSpec& spec() const override { return spec_; }
  void Build(World& world) const override;
  void Reset(World& world, TaskPoints& points, std::mt19937_64& rng) const override;
  void ApplyActions(World& world, const TaskPoints& points, const Eigen::MatrixXf& actions) const override;
  void Observe(const World& world, const TaskPoints& points, Eigen::MatrixXf* obs) const override;
  void State(const World& world, const TaskPoints& points, Eigen::VectorXf* state) const override;
  bool Rewards(const World& world, const TaskPoints& points, const std::vector<Eigen::Vector2d>& before,
               Eigen::VectorXf* rewards, StepInfo* info) const override;
  // Turn towards the goal, drive when roughly facing it: straight through the centre.
  Eigen::MatrixXf ScriptedActions(const World& world, const TaskPoints& points) const override;
  // The roundabout: the formation turning about the centre without a contact.
  Eigen::MatrixXf DemonstrationActions(const World& world, const TaskPoints& points) const override;

  // Robot start positions (goals are their negatives) and obstacle centres.
  const std::vector<Eigen::Vector2d>& starts() const { return starts_; }
  const std::vector<Eigen::Vector2d>& obstacles() const { return obstacles_; }

  static constexpr double kRobotRadius = 0.037;       // e-puck, m.
  static constexpr double kMaxWheelSpeed = 0.15;      // m/s at action 1.
  static constexpr double kAxle = 0.053;              // m between wheels.
  static constexpr double kGoalTolerance = 0.03;      // m: "at the goal".
  static constexpr double kRiskyGap = 0.05;           // m between robot surfaces (paper: 5 cm).
  static constexpr double kObstaclePenaltyRadius = 0.12;  // m from an obstacle centre.
  static constexpr double kObstacleHalf = 0.04;           // m, square-footprint boxes.

 private:
  Eigen::Vector2d Goal(const TaskPoints& points, int i) const { return {points(2 * i), points(2 * i + 1)}; }
  // Wheel speeds (num_agents × 2) as this task's actions: themselves, or the
  // nearest point of the discrete wheel-speed grid.
  Eigen::MatrixXf AsActions(const Eigen::MatrixXf& wheels) const;
  FormationChangeObserver observer_;  // Observe's rules, shared with robots' policy nodes.
  TaskSpec spec_;
  FormationChangeOptions options_;
  std::vector<Eigen::Vector2d> starts_;
  std::vector<Eigen::Vector2d> obstacles_;
};

}  // namespace pse::sim
