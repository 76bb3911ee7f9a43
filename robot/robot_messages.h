// What a robot's policy node and the motion-capture stand-in say to each
// other in ROS 2's terms: each robot's namespace and topics, its pose as a
// geometry_msgs/PoseStamped and its wheel command as a geometry_msgs/Twist
// (a differential drive: linear.x and angular.z).
//
//   robot i: /<prefix>i/pose     (PoseStamped, sensor-data QoS; frame "world", arena centre at the origin)
//            /<prefix>i/cmd_vel  (Twist, default QoS)
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>

#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/Twist.h"

namespace pse::robot {

inline constexpr char kDefaultNamespacePrefix[] = "robot_";
inline constexpr char kWorldFrame[] = "world";

std::string PoseTopic(const std::string& prefix, int robot);     // "/robot_3/pose"
std::string CommandTopic(const std::string& prefix, int robot);  // "/robot_3/cmd_vel"

// A robot's pose in the plane, as the policy sees it.
struct PlanarPose {
  Eigen::Vector2d position;  // m.
  Eigen::Vector2d heading;   // Unit body x-axis in the xy plane.
  int64_t stamp_ns = 0;      // header.stamp, ns since the Unix epoch.
};

// A PoseStamped of a body at `position` turned by `yaw` about z. frame_id
// points at kWorldFrame (static storage).
geometry_msgs_msg_dds__PoseStamped_ MakePoseStamped(const Eigen::Vector3d& position, double yaw, int64_t stamp_ns);
// The planar pose of a PoseStamped; nullopt if a value is not finite, the
// stamp's nanoseconds are not below 1e9, or the quaternion's heading is
// undefined (a robot pointing straight up).
std::optional<PlanarPose> PlanarPoseOf(const geometry_msgs_msg_dds__PoseStamped_& pose);

// Wheel speeds in the task's units (−1..1 of the maximum) and the body twist
// of a differential drive.
struct DifferentialDrive {
  double max_wheel_speed;  // m/s at wheel command 1.
  double axle;             // m between the wheels.
};
// Clamps each wheel to [−1, 1], then linear.x = (l + r)/2, angular.z = (r − l)/axle.
geometry_msgs_msg_dds__Twist_ TwistOfWheels(const DifferentialDrive& drive, double left, double right);
// The inverse (unclamped); nullopt if linear.x or angular.z is not finite.
std::optional<Eigen::Vector2d> WheelsOfTwist(const DifferentialDrive& drive, const geometry_msgs_msg_dds__Twist_& twist);

}  // namespace pse::robot
