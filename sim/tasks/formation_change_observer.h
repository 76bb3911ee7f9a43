// Formation change's observations from robot poses alone, with no world: what
// the task computes from its Bullet world and what a robot's policy node
// (robot/) computes from motion-capture poses, so both see the same numbers.
//
//   FormationChangeObserver observer(8, /*discrete_wheels=*/false, options);
//   observer.ObserveRobot(i, kinematics, observer.DefaultGoals(), row.data());
#pragma once

#include <Eigen/Core>

#include <vector>

#include "sim/task_spec.h"
#include "sim/tasks/formation_change_options.h"

namespace pse::sim {

// Every robot's planar pose (and velocity, where observed), robots 0..N−1.
struct RobotKinematics {
  std::vector<Eigen::Vector2d> positions;   // m, arena centre at the origin.
  std::vector<Eigen::Vector2d> headings;    // Unit body x-axes in the xy plane.
  std::vector<Eigen::Vector2d> velocities;  // m/s; may stay empty unless options.observe_velocities.
};

class FormationChangeObserver {
 public:
  // Throws pse::Error as FormationChangeTask::MakeSpec does.
  FormationChangeObserver(int robots, bool discrete_wheels, const FormationChangeOptions& options);

  const TaskSpec& spec() const { return spec_; }
  const FormationChangeOptions& options() const { return options_; }
  // The obstacles' centres: the quarter turns of one point beside the paths
  // and of its mirror image, so that the flat world has the whole dihedral group.
  const std::vector<Eigen::Vector2d>& obstacles() const { return obstacles_; }
  // Robot i's goal: the start slot opposite its own (the task's goals, laid
  // out as TaskPoints: x0, y0, x1, y1, …).
  Eigen::VectorXd DefaultGoals() const;

  // Robot i's observation (spec().obs_dim values) into `out`. Throws
  // pse::Error if `kinematics` lacks a robot or the velocities it needs.
  void ObserveRobot(int i, const RobotKinematics& kinematics, const Eigen::VectorXd& goals, float* out) const;
  // Every robot's: num_agents × obs_dim.
  void Observe(const RobotKinematics& kinematics, const Eigen::VectorXd& goals, Eigen::MatrixXf* obs) const;

 private:
  TaskSpec spec_;
  FormationChangeOptions options_;
  std::vector<Eigen::Vector2d> obstacles_;
};

}  // namespace pse::sim
