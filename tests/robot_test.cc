// What a robot's policy node computes from motion-capture poses is what the
// simulated task computes from its world: the same observations, poses that
// survive the trip through ROS 2 messages, twists that invert to the same
// wheel speeds, and a stale pose that stops the robot.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "robot/policy_node.h"
#include "robot/pose_board.h"
#include "robot/robot_messages.h"
#include "robot/ros2_endpoints.h"
#include "sim/make_env.h"
#include "sim/tasks/formation_change.h"

namespace pse::robot {
namespace {

using Clock = PoseBoard::Clock;
using std::chrono::milliseconds;

// Formation change as configs/formation_change.pbtxt sets it, on uneven ground.
sim::EnvOptions ShippedOptions(bool observe_velocities) {
  sim::EnvOptions o;
  o.level = 2;
  o.formation_change.body_frame = true;
  o.formation_change.observe_centre = true;
  o.formation_change.team_reward = true;
  o.formation_change.observe_velocities = observe_velocities;
  o.formation_change.observed_robots = observe_velocities ? 2 : 1;
  return o;
}

// Every robot's pose as pse mocap publishes it, read back as pse-robot reads it.
void RecordWorld(const sim::Env& env, int64_t stamp_ns, PoseBoard* board) {
  for (int i = 0; i < env.spec().num_agents; ++i) {
    const Eigen::Vector2d h = env.world().Heading(i);
    const auto msg = MakePoseStamped(env.world().Position(i), std::atan2(h.y(), h.x()), stamp_ns);
    const auto pose = PlanarPoseOf(msg);
    ASSERT_TRUE(pose.has_value());
    EXPECT_EQ(pose->stamp_ns, stamp_ns);
    board->Record(i, *pose, Clock::now());
  }
}

TEST(RobotObservationTest, PosesThroughRos2MessagesObserveAsTheSimulatedTask) {
  for (bool velocities : {false, true}) {
    SCOPED_TRACE(velocities ? "with velocities" : "poses only");
    const sim::EnvOptions options = ShippedOptions(velocities);
    auto env = sim::MakeEnv(proto::FORMATION_CHANGE, options);
    const sim::FormationChangeObserver observer(8, false, options.formation_change);
    env->Reset(11);
    std::mt19937_64 rng(3);
    PoseBoard board(8, milliseconds(300));
    int64_t stamp = 1'700'000'000'000'000'000;
    RecordWorld(*env, stamp, &board);
    double worst = 0;
    for (int t = 0; t < 60; ++t) {
      env->Step(env->RandomActions(rng));
      stamp += 100'000'000;  // The task's control step, 0.1 s.
      RecordWorld(*env, stamp, &board);
      std::string why;
      const auto kinematics = board.Fresh(Clock::now(), milliseconds(1000), &why);
      ASSERT_TRUE(kinematics.has_value()) << why;
      Eigen::MatrixXf from_poses;
      observer.Observe(*kinematics, observer.DefaultGoals(), &from_poses);
      const Eigen::MatrixXf from_world = env->Observations();
      ASSERT_EQ(from_poses.cols(), from_world.cols());
      if (!velocities) {
        worst = std::max(worst, double((from_poses - from_world).cwiseAbs().maxCoeff()));
      } else {
        // Velocities are estimated from successive poses: the task's own are
        // the physics' at the step's end. Everything else is exact.
        const int poses_part = from_world.cols() - 2 * options.formation_change.observed_robots;
        worst = std::max(worst, double((from_poses.leftCols(poses_part) - from_world.leftCols(poses_part))
                                           .cwiseAbs()
                                           .maxCoeff()));
      }
    }
    EXPECT_LE(worst, 1e-5);
  }
}

TEST(RobotObservationTest, GoalsAreTheOppositeStartSlots) {
  const sim::FormationChangeObserver observer(8, false, {});
  auto env = sim::MakeEnv(proto::FORMATION_CHANGE, sim::EnvOptions{});
  env->Reset(5);
  EXPECT_LE((observer.DefaultGoals() - env->points()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RobotMessagesTest, TwistsInvertToTheWheelSpeedsTheyCameFrom) {
  const DifferentialDrive drive{sim::FormationChangeTask::kMaxWheelSpeed, sim::FormationChangeTask::kAxle};
  for (const Eigen::Vector2d& w : {Eigen::Vector2d(0.3, -0.7), Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 0.25)}) {
    const auto twist = TwistOfWheels(drive, w.x(), w.y());
    const auto back = WheelsOfTwist(drive, twist);
    ASSERT_TRUE(back.has_value());
    EXPECT_LE((*back - w).cwiseAbs().maxCoeff(), 1e-12);
  }
  const auto clamped = WheelsOfTwist(drive, TwistOfWheels(drive, 3.0, -2.0));
  ASSERT_TRUE(clamped.has_value());
  EXPECT_LE((*clamped - Eigen::Vector2d(1, -1)).cwiseAbs().maxCoeff(), 1e-12) << "wheels saturate at ±1";
  geometry_msgs_msg_dds__Twist_ bad{};
  bad.linear.x = std::nan("");
  EXPECT_FALSE(WheelsOfTwist(drive, bad).has_value());
}

TEST(RobotMessagesTest, PosesWithoutAPlanarHeadingOrWithNaNAreRefused) {
  auto msg = MakePoseStamped({0.1, 0.2, 0.0}, 0.5, 1);
  EXPECT_TRUE(PlanarPoseOf(msg).has_value());
  msg.pose.position.x = std::nan("");
  EXPECT_FALSE(PlanarPoseOf(msg).has_value());
  msg = MakePoseStamped({0.1, 0.2, 0.0}, 0.5, 1);
  msg.pose.orientation = {0, std::sqrt(0.5), 0, std::sqrt(0.5)};  // Body x-axis straight down: no heading.
  EXPECT_FALSE(PlanarPoseOf(msg).has_value());
  msg = MakePoseStamped({0.1, 0.2, 0.0}, 0.5, 1);
  msg.header.stamp.nanosec = 1000000000;
  EXPECT_FALSE(PlanarPoseOf(msg).has_value());
  EXPECT_EQ(PlanarPoseOf(MakePoseStamped({0, 0, 0}, 0, -1))->stamp_ns, -1) << "stamps before 1970 round-trip";
}

TEST(PoseBoardTest, AMissingOrStalePoseNamesTheRobotAndReorderedPosesAreIgnored) {
  PoseBoard board(2, milliseconds(300));
  std::string why;
  const auto now = Clock::now();
  EXPECT_FALSE(board.Fresh(now, milliseconds(300), &why).has_value());
  EXPECT_NE(why.find("robot 0"), std::string::npos) << why;
  board.Record(0, {{0, 0}, {1, 0}, 2'000'000'000}, now);
  board.Record(1, {{1, 0}, {1, 0}, 2'000'000'000}, now - milliseconds(500));
  EXPECT_FALSE(board.Fresh(now, milliseconds(300), &why).has_value());
  EXPECT_NE(why.find("robot 1 is 500 ms old"), std::string::npos) << why;
  board.Record(1, {{1.1, 0}, {1, 0}, 2'100'000'000}, now);
  auto k = board.Fresh(now, milliseconds(300), &why);
  ASSERT_TRUE(k.has_value()) << why;
  EXPECT_NEAR(k->velocities[1].x(), 1.0, 1e-9) << "0.1 m in 0.1 s";
  EXPECT_FALSE(board.Record(1, {{9, 9}, {1, 0}, 2'050'000'000}, now));  // Older than the one held: reordered.
  k = board.Fresh(now, milliseconds(300), &why);
  ASSERT_TRUE(k.has_value()) << why;
  EXPECT_NEAR(k->positions[1].x(), 1.1, 1e-12);
  // A mocap whose clock went back: once the held pose is older than the window, the new one counts.
  EXPECT_TRUE(board.Record(1, {{1.2, 0}, {1, 0}, 1'000'000'000}, now + milliseconds(400)));
  k = board.Fresh(now + milliseconds(400), milliseconds(300), &why);
  ASSERT_FALSE(k.has_value()) << "robot 0's pose is 400 ms old by now";
  EXPECT_TRUE(board.Record(0, {{0, 0}, {1, 0}, 0}, now + milliseconds(400)));  // Unstamped: always taken.
  k = board.Fresh(now + milliseconds(400), milliseconds(300), &why);
  ASSERT_TRUE(k.has_value()) << why;
  EXPECT_NEAR(k->positions[1].x(), 1.2, 1e-12);
  EXPECT_EQ(k->velocities[1], Eigen::Vector2d::Zero()) << "no velocity across a jump back in time";
}

TEST(RobotNamesTest, Ros2TopicsAndRobotListsParseAsDocumented) {
  EXPECT_EQ(Ros2DdsTopic("/robot_3/cmd_vel"), "rt/robot_3/cmd_vel");
  EXPECT_EQ(Ros2DdsTopic("robot_3/pose"), "rt/robot_3/pose");
  EXPECT_THROW(Ros2DdsTopic(""), Error);
  EXPECT_EQ(CommandTopic("robot_", 3), "/robot_3/cmd_vel");
  EXPECT_EQ(PoseTopic("epuck", 0), "/epuck0/pose");
  EXPECT_EQ(ParseRobotList("3", 8), std::vector<int>{3});
  EXPECT_EQ(ParseRobotList("0-3", 8), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(ParseRobotList("0,2,5-6", 8), (std::vector<int>{0, 2, 5, 6}));
  EXPECT_THROW(ParseRobotList("8", 8), Error);
  EXPECT_THROW(ParseRobotList("3-1", 8), Error);
  EXPECT_THROW(ParseRobotList("x", 8), Error);
  EXPECT_THROW(ParseRobotList("0,0-1", 8), Error) << "a robot twice: two writers on one topic";
  EXPECT_THROW(ParseRobotList("", 8), Error);
}

}  // namespace
}  // namespace pse::robot
