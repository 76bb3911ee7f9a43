// pse-robot: the policy node of one robot (robot/policy_node.h). Run one per
// robot, on the robot or beside it; pse robots starts a set for pse mocap.
#include <cstdio>

#include "robot/policy_node.h"

int main(int argc, char** argv) {
  try {
    pse::Flags flags("pse-robot --config FILE --robot I [--weights FILE] [--hz 10] [--stale-ms 300]",
                     "Drives robot I of a formation-change run: hears every robot's pose (ROS 2 PoseStamped on\n"
                     "rt/<prefix>J/pose), runs the policy's mode on its observation and publishes wheel commands\n"
                     "(ROS 2 Twist on rt/<prefix>I/cmd_vel) at --hz. Follows the run's weights topic through the\n"
                     "actors' gate and keeps the weights it has when the learner goes away; a pose older than\n"
                     "--stale-ms stops the robot until fresh poses come. No LibTorch: the Eigen policy.");
    flags.String("robot", "", "robot index, or a list (0-3, 0,2) for one computer driving several")
        .String("weights", "", "drive with this weights file (pse pull-weights) until the topic brings newer")
        .Bool("pin-weights", "drive the --weights file only, never the weights topic")
        .Double("hz", 10, "commands per second")
        .Int("stale-ms", 300, "a pose older than this stops the robot")
        .String("namespace-prefix", "robot_", "robot I's ROS 2 namespace is /<prefix>I")
        .Double("duration", 0, "seconds to run (0: until SIGTERM / Ctrl-C)");
    pse::ServiceContext ctx("robot", std::vector<std::string>(argv + 1, argv + argc), flags);
    if (ctx.help_shown()) return 0;
    pse::robot::PolicyNodeOptions options;
    options.robots = pse::robot::ParseRobotList(ctx.flags().GetString("robot"), 8);
    options.hz = ctx.flags().GetDouble("hz");
    options.stale = std::chrono::milliseconds(ctx.flags().GetInt("stale-ms"));
    options.namespace_prefix = ctx.flags().GetString("namespace-prefix");
    options.weights_file = ctx.flags().GetString("weights");
    options.pin_weights = ctx.flags().GetBool("pin-weights");
    options.duration_s = ctx.flags().GetDouble("duration");
    pse::robot::RunPolicyNode(ctx, options);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pse-robot: %s\n", e.what());
    return 1;
  }
}
