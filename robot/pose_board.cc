#include "robot/pose_board.h"

namespace pse::robot {

bool PoseBoard::Record(int i, const PlanarPose& pose, Clock::time_point arrival) {
  Slot& s = slots_[static_cast<size_t>(i)];
  const bool unstamped = pose.stamp_ns == 0 || s.pose.stamp_ns == 0;
  if (s.heard && !unstamped && pose.stamp_ns <= s.pose.stamp_ns && arrival - s.arrival <= reorder_window_) return false;
  // Velocity from the two poses, over their stamps (or arrivals, unstamped); none across a gap or a jump back.
  const double dt = unstamped ? std::chrono::duration<double>(arrival - s.arrival).count()
                              : 1e-9 * static_cast<double>(pose.stamp_ns - s.pose.stamp_ns);
  s.velocity = s.heard && dt > 1e-3 && dt <= 1.0 ? Eigen::Vector2d((pose.position - s.pose.position) / dt)
                                                  : Eigen::Vector2d::Zero();
  s.heard = true;
  s.pose = pose;
  s.arrival = arrival;
  return true;
}

std::optional<sim::RobotKinematics> PoseBoard::Fresh(Clock::time_point now, std::chrono::milliseconds max_age,
                                                     std::string* why) const {
  sim::RobotKinematics k;
  for (size_t i = 0; i < slots_.size(); ++i) {
    const Slot& s = slots_[i];
    if (!s.heard) {
      *why = "no pose of robot " + std::to_string(i) + " yet";
      return std::nullopt;
    }
    const auto age = std::chrono::duration_cast<std::chrono::milliseconds>(now - s.arrival);
    if (age > max_age) {
      *why = "the pose of robot " + std::to_string(i) + " is " + std::to_string(age.count()) + " ms old";
      return std::nullopt;
    }
    k.positions.push_back(s.pose.position);
    k.headings.push_back(s.pose.heading);
    k.velocities.push_back(s.velocity);
  }
  return k;
}

}  // namespace pse::robot
