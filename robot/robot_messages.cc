#include "robot/robot_messages.h"

#include <algorithm>
#include <cmath>

namespace pse::robot {

std::string PoseTopic(const std::string& prefix, int robot) { return "/" + prefix + std::to_string(robot) + "/pose"; }

std::string CommandTopic(const std::string& prefix, int robot) {
  return "/" + prefix + std::to_string(robot) + "/cmd_vel";
}

geometry_msgs_msg_dds__PoseStamped_ MakePoseStamped(const Eigen::Vector3d& position, double yaw, int64_t stamp_ns) {
  geometry_msgs_msg_dds__PoseStamped_ m{};
  // builtin_interfaces/Time: whole seconds (floor) and the nanoseconds past them, in [0, 1e9).
  const int64_t sec = stamp_ns >= 0 ? stamp_ns / 1000000000 : -((-stamp_ns + 999999999) / 1000000000);
  m.header.stamp.sec = static_cast<int32_t>(sec);  // ROS 2's own limit: int32 seconds (year 2038).
  m.header.stamp.nanosec = static_cast<uint32_t>(stamp_ns - sec * 1000000000);
  m.header.frame_id = const_cast<char*>(kWorldFrame);
  m.pose.position.x = position.x();
  m.pose.position.y = position.y();
  m.pose.position.z = position.z();
  m.pose.orientation.z = std::sin(0.5 * yaw);
  m.pose.orientation.w = std::cos(0.5 * yaw);
  return m;
}

std::optional<PlanarPose> PlanarPoseOf(const geometry_msgs_msg_dds__PoseStamped_& m) {
  const auto& p = m.pose.position;
  const auto& q = m.pose.orientation;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) ||
      !std::isfinite(q.w) || m.header.stamp.nanosec >= 1000000000u) {
    return std::nullopt;
  }
  // The body x-axis, rotated by q, projected onto the plane (first column of R(q)).
  const Eigen::Vector2d axis(1 - 2 * (q.y * q.y + q.z * q.z), 2 * (q.x * q.y + q.w * q.z));
  if (!(axis.norm() > 1e-9)) return std::nullopt;
  PlanarPose pose;
  pose.position = {p.x, p.y};
  pose.heading = axis.normalized();
  pose.stamp_ns = int64_t{m.header.stamp.sec} * 1000000000 + m.header.stamp.nanosec;
  return pose;
}

geometry_msgs_msg_dds__Twist_ TwistOfWheels(const DifferentialDrive& drive, double left, double right) {
  const double l = std::clamp(left, -1.0, 1.0) * drive.max_wheel_speed;
  const double r = std::clamp(right, -1.0, 1.0) * drive.max_wheel_speed;
  geometry_msgs_msg_dds__Twist_ t{};
  t.linear.x = 0.5 * (l + r);
  t.angular.z = (r - l) / drive.axle;
  return t;
}

std::optional<Eigen::Vector2d> WheelsOfTwist(const DifferentialDrive& drive, const geometry_msgs_msg_dds__Twist_& t) {
  if (!std::isfinite(t.linear.x) || !std::isfinite(t.angular.z)) return std::nullopt;
  const double half_turn = 0.5 * t.angular.z * drive.axle;
  return Eigen::Vector2d((t.linear.x - half_turn) / drive.max_wheel_speed,
                         (t.linear.x + half_turn) / drive.max_wheel_speed);
}

}  // namespace pse::robot
