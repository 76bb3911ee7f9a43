# Robots: a policy node per robot (pse-robot) speaking ROS 2 on the wire, and
# the motion-capture stand-in that closes the loop in simulation.

# ROS 2 endpoints and messages: the idlc-compiled interfaces, no simulator.
pse_library(pse_ros2 SRCS ros2_endpoints.cc robot_messages.cc DEPS pse_ros2_msgs pse_bus Eigen3::Eigen)

# The policy node: poses in, Eigen policy, wheel commands out. Never LibTorch, never Bullet.
pse_library(pse_policy_node SRCS policy_node.cc pose_board.cc
  DEPS pse_ros2 pse_core pse_task_specs pse_eigen_policy pse_gated_weights pse_policy_fit)
pse_executable(pse-robot SRCS main.cc DEPS pse_policy_node)

# The mocap stand-in: the task's Bullet world in real time (pse mocap, pse robots).
pse_library(pse_mocap SRCS mocap_bridge.cc DEPS pse_ros2 pse_rollout pse_sim)
