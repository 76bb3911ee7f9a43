// pse-robot's loop: a policy node for one robot (or a few on one computer),
// an actor without a simulator. It hears every robot's pose, builds its
// robot's observation exactly as the formation-change task does
// (sim/tasks/formation_change_observer.h), runs the policy's mode with the
// Eigen path and publishes the wheel command as a ROS 2 Twist at a fixed rate
// (velocities, where the config observes them, are estimated from successive
// poses: motion capture measures none).
// Weights follow the run's weights topic through the gate actors use; when
// the learner goes away the node keeps driving with the weights it has. A
// pose older than the stale limit stops the robot (zero Twist, counted); it
// drives again when fresh poses come. Whatever ends the node, it leaves its
// robots a zero command.
//
// Each command's DDS source timestamp is the stamp of the pose it answers, so
// whoever reads cmd_vel (pse mocap) measures pose → command latency end to end.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "core/service.h"

namespace pse::robot {

struct PolicyNodeOptions {
  std::vector<int> robots;  // The robots this node drives: usually one.
  double hz = 10;           // Commands per second per robot.
  std::chrono::milliseconds stale{300};  // A pose older than this (at arrival) stops the robot.
  std::string namespace_prefix = "robot_";
  std::string weights_file;  // Drive with these until the topic brings newer weights ("" : wait for the topic).
  bool pin_weights = false;  // Drive weights_file only; never follow the topic (pse robots' comparison with pse eval).
  double duration_s = 0;     // 0: until stopped.
};

// Runs until ctx stops (SIGTERM/SIGINT) or the duration ends. Throws
// pse::Error for a config the node cannot drive (a task other than
// formation change) or a weights file that does not fit the task.
void RunPolicyNode(ServiceContext& ctx, const PolicyNodeOptions& options);

// "3" or "0-3" or "0,2,5": robot indices in [0, robots). Throws pse::Error.
std::vector<int> ParseRobotList(const std::string& text, int robots);

}  // namespace pse::robot
