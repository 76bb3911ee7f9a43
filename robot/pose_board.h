// The newest pose heard of every robot, as a policy node needs them: fresh
// enough to drive on, with velocities estimated from successive poses (motion
// capture measures poses only). Ages are taken on this machine's steady clock
// at arrival, so the mocap's clock need not agree with the robot's.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "robot/robot_messages.h"
#include "sim/tasks/formation_change_observer.h"

namespace pse::robot {

class PoseBoard {
 public:
  using Clock = std::chrono::steady_clock;
  explicit PoseBoard(int robots) : slots_(static_cast<size_t>(robots)) {}

  // Records robot `i`'s pose, arrived at `arrival`. A pose older (by stamp)
  // than the one held is ignored (best-effort samples may arrive reordered).
  void Record(int i, const PlanarPose& pose, Clock::time_point arrival);

  // Every robot's kinematics if each pose arrived within `max_age` of `now`;
  // otherwise nullopt and `*why` names the first robot missing or stale.
  std::optional<sim::RobotKinematics> Fresh(Clock::time_point now, std::chrono::milliseconds max_age,
                                            std::string* why) const;
  // Robot i's newest pose stamp (0 before any).
  int64_t stamp_ns(int i) const { return slots_[static_cast<size_t>(i)].pose.stamp_ns; }

 private:
  struct Slot {
    bool heard = false;
    PlanarPose pose;
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
    Clock::time_point arrival;
  };
  std::vector<Slot> slots_;
};

}  // namespace pse::robot
