// The motion-capture stand-in that closes the robot loop in simulation
// (hardware-in-the-loop without the hardware): the task's Bullet world
// stepped in real time, every robot's pose published as a mocap bridge would
// (geometry_msgs/PoseStamped on /<prefix>i/pose), and the Twist commands heard
// on /<prefix>i/cmd_vel applied as wheel speeds. Policy nodes (pse-robot)
// drive it; what it measures is what `pse eval` measures of the same weights
// and seeds, plus the loop's own timing.
//
// Each step of 1/speed × the task's control step applies each robot's newest
// command: on time if it answers the poses just published (its DDS source
// timestamp is their stamp, robot/policy_node.h), late if it answers older
// ones of this episode, missing if it answers none (a robot that stopped, or
// none heard: the robot stands). An episode starts once every robot answered
// one of its first poses.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/bus/participant.h"
#include "proto/config.pb.h"
#include "rollout/policy_eval.h"

namespace pse::robot {

struct MocapOptions {
  int episodes = 20;
  uint64_t seed = 1000000;  // Episode e resets with seed + e, as pse eval's --seed.
  double speed = 1.0;       // Real-time factor: 2 steps the world twice as fast (commands must keep up).
  std::string namespace_prefix = "robot_";
  std::chrono::milliseconds start_timeout{20000};  // For every robot to answer an episode's first poses.
  std::function<bool()> stopping = [] { return false; };
  std::function<void(int episode, const rollout::EvalResult& so_far)> on_episode;  // Progress.
};

struct MocapResult {
  rollout::EvalResult eval;  // As pse eval counts: return, success, risky-state rate.
  int64_t commands_on_time = 0, commands_late = 0, commands_missing = 0;  // Per robot and step.
  std::vector<double> latency_ms;  // Pose stamp → command received, one per command that answered a pose.
  double command_hz = 0;           // Commands received per robot per second while the episodes stepped.
  double step_hz = 0;              // Steps per second achieved.

  // Quantile q ∈ [0, 1] of latency_ms (0 if none).
  double LatencyQuantile(double q) const;
};

// Throws pse::Error for a task other than formation change, or if the robots
// do not answer an episode's first poses within start_timeout.
MocapResult RunMocap(bus::Participant& participant, const proto::ExperimentConfig& config, const MocapOptions& options);

}  // namespace pse::robot
