// Wildlife monitoring (van der Pol et al., ICLR 2022): drones trap a poacher
// on a toroidal grid. A grid world, not a Bullet one: the drones' and the
// poacher's cells are the task points and GridStep moves them.
//
// Rules (../shared/wildlife.md §1, as the released marlenvs code):
//   - grid_size × grid_size torus, N drones (3) and one poacher on distinct
//     cells at reset; 5 actions per drone: stay, +x, +y, −x, −y;
//   - the poacher stays with probability 0.2, else moves in one of the four
//     directions uniformly, ignoring drones;
//   - drones whose next cells coincide all stay where they were (colliders);
//   - trap: exactly one drone on the poacher's cell *before* its move and at
//     least one non-colliding drone at plain (unwrapped) Manhattan distance 1
//     from it: +1 to the lander and each assistant, the episode ends;
//   - every drone gets the team sum: −0.05 per step plus the trap's reward;
//     100-step episodes.
// Symmetry breaking (PSE supplement §4.2: with probability 0.1·level a drone
// "will transition to a different state than initially intended"): with
// GridSlip::kReplace (the default) the drone's move is replaced by the
// world's +x move; with kDrift it ends one cell further along +x than it
// meant to. A uniformly random wrong cell would keep the rotation symmetry
// in distribution; a slip along a world axis (like the other tasks' +x noise
// bias) breaks it.
//
// Observation per drone: an S×S egocentric image (S = 3·grid_size; each cell
// a 3×3 block, the drone a "+" at the centre block, the poacher an "×" at its
// toroidal offset) and the drone's own centred cell (x, y). The global state
// is every drone's observation, drone by drone. Const and thread-safe, as
// every Task.
#pragma once

#include "sim/env_options.h"
#include "sim/task.h"

namespace pse::sim {

class WildlifeTask : public Task {
 public:
  explicit WildlifeTask(int grid_size, GridSlip slip = GridSlip::kReplace, int drones = 3);

  // The spec alone (wildlife_spec.cc). Throws pse::Error for an even or too
  // small grid.
  static TaskSpec MakeSpec(int grid_size, int drones = 3);
  static constexpr double kStepReward = -0.05;  // Team sum per step.
  static constexpr double kSlipPerLevel = 0.1;  // Probability of a slip per unit of level.
  static constexpr double kPoacherStay = 0.2;

  const TaskSpec& spec() const override { return spec_; }
  void Build(World&) const override {}
  void Reset(World& world, TaskPoints& points, std::mt19937_64& rng) const override;
  void ApplyActions(World&, const TaskPoints&, const Eigen::MatrixXf&) const override;
  void Observe(const World& world, const TaskPoints& points, Eigen::MatrixXf* obs) const override;
  void State(const World& world, const TaskPoints& points, Eigen::VectorXf* state) const override;
  bool Rewards(const World&, const TaskPoints&, const std::vector<Eigen::Vector2d>&, Eigen::VectorXf*,
               StepInfo*) const override;
  Eigen::MatrixXf ScriptedActions(const World& world, const TaskPoints& points) const override;
  bool GridStep(TaskPoints& points, const Eigen::MatrixXf& actions, double level, std::mt19937_64& rng,
                const symmetry::GroupElement* carrier, Eigen::VectorXf* rewards, StepInfo* info) const override;
  void CheckPoints(const TaskPoints& points) const override;

 private:
  // Wraps a centred coordinate onto the torus, into [−m, m].
  int Wrap(int v) const;
  void DrawObservation(const TaskPoints& points, int drone, float* row) const;

  TaskSpec spec_;
  GridSlip slip_;
  int half_;  // m = (grid_size − 1) / 2.
};

}  // namespace pse::sim
