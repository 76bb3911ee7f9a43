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
  // `reorder_window`: how long a held pose outranks one with an older stamp.
  PoseBoard(int robots, std::chrono::milliseconds reorder_window)
      : slots_(static_cast<size_t>(robots)), reorder_window_(reorder_window) {}

  // Records robot `i`'s pose, arrived at `arrival`; false if it was ignored:
  // a stamp no newer than the one held, which arrived within the reorder
  // window (best-effort samples may arrive reordered). After the window a
  // pose is taken whatever its stamp (a mocap whose clock was reset must not
  // stop the robot for good), and stamp 0 (a bridge that stamps nothing) is
  // always taken, timed by its arrival.
  bool Record(int i, const PlanarPose& pose, Clock::time_point arrival);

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
  std::chrono::milliseconds reorder_window_;
};

}  // namespace pse::robot
