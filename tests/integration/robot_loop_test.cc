// Robots on the wire: a pse-robot process, heard by a plain Cyclone DDS
// reader built from the ROS 2 interface definitions, as a ROS 2 node on
// rmw_cyclonedds_cpp would hear it (topic rt/…/cmd_vel, type
// geometry_msgs::msg::dds_::Twist_, ROS 2's QoS); it stops when poses go
// stale and drives again when they return. Then the loop closed in
// simulation: pse robots (pse-robot nodes driving pse mocap's world) beside
// pse eval on the same weights and seeds.
#include <dds/dds.h>
#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>

#include <onnx/onnx_pb.h>

#include "core/bus/publisher.h"
#include "core/bus/topics.h"
#include "core/config/config.h"
#include "core/file_io.h"
#include "core/http_get.h"
#include "core/process.h"
#include "core/service.h"
#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/Twist.h"
#include "nn/model_spec.h"
#include "sim/task_specs.h"
#include "sim/tasks/formation_change.h"
#include "tests/util/random_snapshot.h"
#include "tests/util/test_util.h"

namespace pse {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

// The shipped formation-change config on this test's own DDS domain and run,
// and a random policy that fits it, written to `dir`.
struct RobotFixture {
  std::string dir, config_path, weights_path, prefix;
  uint32_t domain = 0;

  explicit RobotFixture(const std::string& name) {
    const bus::BusOptions bus = testing::HermeticBusOptions(name);
    domain = bus.domain_id;
    prefix = "t" + std::to_string(::getpid()) + "_robot_";  // ROS 2 topics have no partition: names isolate runs.
    dir = ::testing::TempDir() + "/" + bus.run_id;
    fs::remove_all(dir);
    fs::create_directories(dir);
    proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/formation_change.pbtxt"));
    config.set_run_id(bus.run_id);
    config.mutable_bus()->set_dds_domain(domain);
    std::string text;
    google::protobuf::TextFormat::PrintToString(config, &text);
    config_path = dir + "/config.pbtxt";
    WriteFileAtomically(config_path, text);
    const sim::EnvOptions env = sim::EnvOptionsFromConfig(config);
    const sim::TaskSpec spec = sim::FormationChangeTask::MakeSpec(8, false, env.formation_change);
    weights_path = dir + "/weights.pb";
    WriteFileAtomically(weights_path,
                        testing::RandomMlpSnapshot(nn::MlpSpec(spec.obs_dim, spec.state_dim, 2, false, {64, 64}, true), 5)
                            .SerializeAsString());
    starts = spec.agent_anchors;
  }
  std::vector<Eigen::Vector2d> starts;
};

dds_qos_t* Qos(bool reliable, int depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  return q;
}

TEST(RobotWireTest, APlainCycloneReaderOfTheRos2InterfacesHearsTheNodeWhichStopsOnStalePoses) {
  const RobotFixture f("robot-wire");
  SpawnOptions to_log;
  to_log.stdout_file = f.dir + "/robot.log";
  ChildProcess robot({testing::BinaryPath("pse-robot"), "--config", f.config_path, "--robot", "3", "--weights",
                      f.weights_path, "--hz", "20", "--stale-ms", "300", "--namespace-prefix", f.prefix},
                     to_log);
  // The plain side: Cyclone's C API on the loopback configuration, the default partition, the idlc types.
  bus::BusOptions options = testing::HermeticBusOptions("robot-wire");
  bus::Participant participant(options);
  const dds_entity_t pp = participant.dds_participant();
  const std::string cmd_topic = "rt/" + f.prefix + "3/cmd_vel";
  const dds_entity_t cmd = dds_create_topic(pp, &geometry_msgs_msg_dds__Twist__desc, cmd_topic.c_str(), nullptr, nullptr);
  ASSERT_GT(cmd, 0);
  char type_name[128] = {};
  ASSERT_GE(dds_get_type_name(cmd, type_name, sizeof(type_name)), 0);  // 0.10 returns the length.
  EXPECT_STREQ(type_name, "geometry_msgs::msg::dds_::Twist_");
  dds_qos_t* reader_qos = Qos(/*reliable=*/true, 10);
  const dds_entity_t reader = dds_create_reader(pp, cmd, reader_qos, nullptr);
  dds_delete_qos(reader_qos);
  ASSERT_GT(reader, 0);
  std::vector<dds_entity_t> pose_writers;
  dds_qos_t* sensor_qos = Qos(/*reliable=*/false, 5);
  for (int j = 0; j < 8; ++j) {
    const std::string name = "rt/" + f.prefix + std::to_string(j) + "/pose";
    const dds_entity_t t = dds_create_topic(pp, &geometry_msgs_msg_dds__PoseStamped__desc, name.c_str(), nullptr, nullptr);
    pose_writers.push_back(dds_create_writer(pp, t, sensor_qos, nullptr));
    ASSERT_GT(pose_writers.back(), 0);
  }
  dds_delete_qos(sensor_qos);

  // The robots at their start slots, facing their goals.
  auto publish_poses = [&] {
    const int64_t now = dds_time();
    for (int j = 0; j < 8; ++j) {
      const Eigen::Vector2d p = f.starts[static_cast<size_t>(j)];
      const double yaw = std::atan2(-p.y(), -p.x());
      geometry_msgs_msg_dds__PoseStamped_ m{};
      m.header.stamp.sec = static_cast<int32_t>(now / 1000000000);
      m.header.stamp.nanosec = static_cast<uint32_t>(now % 1000000000);
      m.header.frame_id = const_cast<char*>("world");
      m.pose.position.x = p.x();
      m.pose.position.y = p.y();
      m.pose.orientation.z = std::sin(0.5 * yaw);
      m.pose.orientation.w = std::cos(0.5 * yaw);
      ASSERT_EQ(dds_write(pose_writers[static_cast<size_t>(j)], &m), DDS_RETCODE_OK);
    }
  };
  // Takes the commands heard; returns how many, and whether the newest moves the robot.
  auto take = [&](bool* moving) {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    int valid = 0;
    const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* t = static_cast<const geometry_msgs_msg_dds__Twist_*>(samples[i]);
      *moving = std::abs(t->linear.x) + std::abs(t->angular.z) > 0;
      ++valid;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    return valid;
  };
  // Runs for `ms` with or without poses; returns the newest command's "moving".
  auto run = [&](bool with_poses, int ms) {
    bool moving = false;
    int heard = 0;
    for (int t = 0; t < ms / 50; ++t) {
      if (with_poses) publish_poses();
      std::this_thread::sleep_for(milliseconds(50));
      heard += take(&moving);
    }
    EXPECT_GT(heard, 0) << "no command in " << ms << " ms";
    return moving;
  };

  ASSERT_TRUE(testing::WaitUntil(
      [&] {
        dds_subscription_matched_status_t s{};
        return dds_get_subscription_matched_status(reader, &s) == DDS_RETCODE_OK && s.current_count > 0;
      },
      milliseconds(15000)))
      << "pse-robot's cmd_vel writer never matched a plain reader of geometry_msgs::msg::dds_::Twist_";
  // What a ROS 2 node learns of the writer from discovery: the topic, the type and the QoS.
  dds_instance_handle_t handles[4];
  ASSERT_EQ(dds_get_matched_publications(reader, handles, 4), 1);
  dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader, handles[0]);
  ASSERT_NE(endpoint, nullptr);
  EXPECT_STREQ(endpoint->topic_name, cmd_topic.c_str());
  EXPECT_STREQ(endpoint->type_name, "geometry_msgs::msg::dds_::Twist_");
  dds_reliability_kind_t reliability{};
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(endpoint->qos, &reliability, &blocking));
  EXPECT_EQ(reliability, DDS_RELIABILITY_RELIABLE);
  dds_durability_kind_t durability{};
  ASSERT_TRUE(dds_qget_durability(endpoint->qos, &durability));
  EXPECT_EQ(durability, DDS_DURABILITY_VOLATILE);
  uint32_t partitions = 0;
  char** names = nullptr;
  if (dds_qget_partition(endpoint->qos, &partitions, &names)) {
    EXPECT_TRUE(partitions == 0 || (partitions == 1 && std::string(names[0]).empty())) << "ROS 2's default partition";
    for (uint32_t i = 0; i < partitions; ++i) dds_free(names[i]);
    dds_free(names);
  }
  dds_builtintopic_free_endpoint(endpoint);

  EXPECT_TRUE(run(/*with_poses=*/true, 1500)) << "fresh poses: the policy drives";
  EXPECT_FALSE(run(/*with_poses=*/false, 1500)) << "no pose for 1.5 s (stale after 300 ms): the robot stands";
  EXPECT_TRUE(run(/*with_poses=*/true, 1500)) << "fresh poses again: it drives again";

  // A learner publishes newer weights: the node follows them through the gate. Then the learner goes away,
  // and the node keeps driving with what it has.
  {
    bus::Publisher<proto::WeightsSnapshot> learner(participant, bus::topics::kWeights);
    proto::WeightsSnapshot newer;
    ASSERT_TRUE(newer.ParseFromString(ReadWholeFile(f.weights_path).value_or("")));
    newer.set_run_id(options.run_id);
    newer.set_version(7);
    newer.set_learner_epoch(42);
    newer.set_epoch_started_unix_ms(std::chrono::duration_cast<milliseconds>(
                                        std::chrono::system_clock::now().time_since_epoch()).count());
    ASSERT_TRUE(learner.Publish(newer));
    const uint16_t port = MetricsPortFromLog(f.dir + "/robot.log");
    ASSERT_NE(port, 0);
    EXPECT_TRUE(testing::WaitUntil(
        [&] {
          publish_poses();
          return PrometheusValue(HttpGet("127.0.0.1", port, "/metrics"), "pse_policy_version{robot_node=\"3\"}")
                     .value_or(0) == 7;
        },
        milliseconds(10000)))
        << "the node did not adopt v7 from the weights topic";
  }
  EXPECT_TRUE(run(/*with_poses=*/true, 1000)) << "the learner is gone: the node drives with the weights it has";

  const uint16_t port = MetricsPortFromLog(f.dir + "/robot.log");
  ASSERT_NE(port, 0) << ReadWholeFile(f.dir + "/robot.log").value_or("");
  const std::string metrics = HttpGet("127.0.0.1", port, "/metrics");
  EXPECT_GT(PrometheusValue(metrics, "pse_robot_commands_total{robot=\"3\",set_by=\"stale_pose\"}").value_or(0), 10)
      << metrics;
  EXPECT_GT(PrometheusValue(metrics, "pse_robot_commands_total{robot=\"3\",set_by=\"policy\"}").value_or(0), 20);
  EXPECT_EQ(PrometheusValue(metrics, "pse_policy_version{robot_node=\"3\"}").value_or(-1), 7);
  EXPECT_EQ(robot.Stop(milliseconds(5000)), 0) << "pse-robot stops cleanly on SIGTERM";
  const std::string log = ReadWholeFile(f.dir + "/robot.log").value_or("");
  EXPECT_NE(log.find("robot 3 stopped: the pose of robot"), std::string::npos) << log;
}

// The JSON object after "key": in pse robots --json.
std::string Section(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": {");
  if (at == std::string::npos) return "";
  return json.substr(at, json.find('}', at) - at + 1);
}

TEST(RobotLoopTest, PolicyNodesDrivingTheMocapWorldMeasureAsPseEvalOnTheSameWeightsAndSeeds) {
  const RobotFixture f("robot-loop");
  const testing::CommandOutcome r = testing::RunPse(
      {"robots", "--config", f.config_path, "--weights", f.weights_path, "--robots", "2", "--episodes", "2", "--speed",
       "2", "--namespace-prefix", f.prefix, "--logs", f.dir + "/logs", "--json"},
      milliseconds(120000));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = testing::LastLine(r.output);
  const std::string loop = Section(json, "loop"), eval = Section(json, "eval");
  ASSERT_FALSE(loop.empty()) << json;
  ASSERT_FALSE(eval.empty()) << json;
  EXPECT_EQ(testing::JsonNumber(loop, "episodes"), 2);
  EXPECT_EQ(testing::JsonNumber(eval, "episodes"), 2);
  const double on_time = testing::JsonNumber(json, "commands_on_time");
  const double all = on_time + testing::JsonNumber(json, "commands_late") + testing::JsonNumber(json, "commands_missing");
  // Each node ticks at its own phase against the mocap's steps: one whose tick falls just before a step
  // answers every pose a step late, which is late, not lost. What must hold is that they answer.
  ASSERT_GT(all, 0) << json;
  EXPECT_GE((on_time + testing::JsonNumber(json, "commands_late")) / all, 0.9) << "commands answer poses: " << json;
  // 10 Hz of simulated time at twice real time.
  EXPECT_NEAR(testing::JsonNumber(json, "command_hz"), 20, 4) << json;
  const double p50 = testing::JsonNumber(json, "latency_ms_p50"), p99 = testing::JsonNumber(json, "latency_ms_p99");
  EXPECT_GT(p50, 0);
  EXPECT_LE(p50, p99);
  EXPECT_LT(p99, 110) << "within two 50 ms command periods and a little: " << json;
  // The same weights and seeds: within the episodes' own spread.
  const double loop_return = testing::JsonNumber(loop, "mean_return"), eval_return = testing::JsonNumber(eval, "mean_return");
  const double spread = std::max(testing::JsonNumber(loop, "std_return"), testing::JsonNumber(eval, "std_return"));
  EXPECT_LE(std::abs(loop_return - eval_return), std::max(2 * spread, 0.05 * std::abs(eval_return)) + 1) << json;
  EXPECT_NEAR(testing::JsonNumber(loop, "risky_state_rate"), testing::JsonNumber(eval, "risky_state_rate"), 0.1) << json;
  EXPECT_NEAR(8 * testing::JsonNumber(eval, "mean_return_per_agent"), eval_return, 1e-3 * std::abs(eval_return))
      << "the per-agent convention: the team return over the 8 robots";
}

TEST(RobotExportTest, TheOnnxModelNamesTheTaskAndItsWheelSpeeds) {
  const RobotFixture f("robot-export");
  const std::string model = f.dir + "/policy.onnx";
  const testing::CommandOutcome r =
      testing::RunPse({"export", "--weights", f.weights_path, "--onnx", model, "--config", f.config_path});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  onnx::ModelProto parsed;
  ASSERT_TRUE(parsed.ParseFromString(ReadWholeFile(model).value_or("")));
  std::map<std::string, std::string> meta;
  for (const auto& e : parsed.metadata_props()) meta[e.key()] = e.value();
  EXPECT_EQ(meta["pse.task"], "formation_change");
  EXPECT_NE(meta["pse.action_meaning"].find("wheel speeds"), std::string::npos) << meta["pse.action_meaning"];
  EXPECT_NE(meta["pse.action_meaning"].find("angular.z"), std::string::npos) << meta["pse.action_meaning"];
  const testing::CommandOutcome none = testing::RunPse({"export", "--weights", f.weights_path});
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("--onnx"), std::string::npos) << none.output;
}

}  // namespace
}  // namespace pse
