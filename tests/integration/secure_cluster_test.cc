// `pse up --secure` end to end: the cluster trains over DDS Security, and
// participants without credentials, with another CA's, or with a role whose
// grant forbids it, neither read the run nor change what its actors follow.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "core/config/config.h"
#include "core/file_io.h"
#include "core/http_get.h"
#include "core/process.h"
#include "tests/util/test_util.h"
#include "tests/util/up_cluster.h"
#include "tools/status_csv.h"

namespace pse {
namespace {

using std::chrono::milliseconds;
using testing::Cluster;

// The value of the first series in a /metrics body whose line holds every
// one of `parts` (name and labels, in any order), or -1.
double Series(const std::string& body, const std::vector<std::string>& parts) {
  std::istringstream lines(body);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    bool all = true;
    for (const std::string& part : parts) all = all && line.find(part) != std::string::npos;
    if (all) return std::stod(line.substr(line.rfind(' ') + 1));
  }
  return -1;
}

double Metric(const Cluster& c, const std::string& service, const std::vector<std::string>& parts) {
  const uint16_t port = c.MetricsPort(service);
  return port == 0 ? -1 : Series(HttpGet("127.0.0.1", port, "/metrics"), parts);
}

struct Peer {
  int exit_code;
  std::string output;
};

// bus_peer MODE… in the cluster's run; `security` = {dir, role} or none.
Peer RunPeer(const Cluster& c, std::vector<std::string> mode, const std::vector<std::string>& security = {}) {
  const proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  std::vector<std::string> argv = {testing::BinaryPath("bus_peer")};
  argv.insert(argv.end(), mode.begin(), mode.end());
  argv.insert(argv.end(), {"--run", c.run, "--domain", std::to_string(config.bus().dds_domain())});
  if (!security.empty()) argv.insert(argv.end(), {"--security-dir", security[0], "--role", security[1]});
  const testing::CommandOutcome outcome = testing::RunCommand(argv, milliseconds(40000));
  return {outcome.exit_code, outcome.output};
}

uint64_t Received(const Peer& peer) {
  const size_t at = peer.output.find("received ");
  return at == std::string::npos ? ~0ull : std::stoull(peer.output.substr(at + 9));
}

TEST(SecureClusterTest, TrainsAndRefusesEveryoneWithoutTheRightGrant) {
  Cluster c = testing::StartCluster("secure", 70, "configs/tiny.pbtxt", {"--secure"});
  ASSERT_TRUE(c.WaitFor("with DDS Security", milliseconds(20000))) << c.Output();
  ASSERT_TRUE(c.WaitFor("learner v", milliseconds(40000))) << c.Output();
  for (const char* actor : {"actor-0", "actor-1"}) {
    ASSERT_TRUE(testing::WaitUntil([&] { return Metric(c, actor, {"pse_policy_version"}) > 0; }, milliseconds(30000)))
        << actor << " never ran a learner version\n" << c.Output();
  }
  const std::string material = c.out + "/security";
  const std::string foreign = c.out + "/foreign-security";
  ASSERT_EQ(testing::RunPse({"security", "init", "--out", foreign, "--roles", "learner,robot"}).exit_code, 0);

  // No credentials: reads nothing, and what it writes reaches no one.
  EXPECT_EQ(Received(RunPeer(c, {"count-weights", "6"})), 0u);
  EXPECT_EQ(RunPeer(c, {"publish-weights", "999999", "20"}).exit_code, 0);
  // A learner identity of another CA: the same.
  EXPECT_EQ(Received(RunPeer(c, {"count-weights", "6"}, {foreign, "robot"})), 0u);
  EXPECT_EQ(RunPeer(c, {"publish-weights", "999998", "20"}, {foreign, "learner"}).exit_code, 0);
  // This run's actor may read weights but not write them; its robot may not write trajectories.
  const Peer actor = RunPeer(c, {"forge-weights", "999997", "5"}, {material, "actor"});
  EXPECT_EQ(actor.exit_code, 1) << actor.output;
  EXPECT_NE(actor.output.find("pse_weights"), std::string::npos) << actor.output;
  const Peer robot_writes = RunPeer(c, {"stream", "1"}, {material, "robot"});
  EXPECT_EQ(robot_writes.exit_code, 1) << robot_writes.output;
  // The robot does read the learner's weights.
  const Peer robot = RunPeer(c, {"count-weights", "6"}, {material, "robot"});
  EXPECT_GT(Received(robot), 0u) << robot.output;

  for (const char* actor_name : {"actor-0", "actor-1"}) {
    EXPECT_LT(Metric(c, actor_name, {"pse_policy_version"}), 999990) << actor_name;
    EXPECT_LE(Metric(c, actor_name, {"pse_policy_version"}), Metric(c, "learner", {"pse_learner_iteration"}) + 1);
    // Nothing forged even arrived to be refused.
    EXPECT_LE(Metric(c, actor_name, {"pse_bus_dropped_total", "pse_weights", "version_jump"}), 0) << actor_name;
  }
  EXPECT_GT(Metric(c, "learner", {"pse_bus_messages_total", "pse_symmetry", "received"}), 0)
      << "the quantifier's D reached the learner";
  EXPECT_GE(Metric(c, "quantifier", {"pse_symmetry_degree{element=\"all\"}"}), 0);

  // pse pull-weights takes the robot identity.
  const std::string pulled = c.out + "/pulled.pb";
  const auto pull = testing::RunPse({"pull-weights", "--config", c.out + "/config.secure.pbtxt", "--run", c.run,
                                     "--out", pulled, "--wait", "20"});
  EXPECT_EQ(pull.exit_code, 0) << pull.output;
  EXPECT_TRUE(std::filesystem::exists(pulled)) << pull.output;

  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(90000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(10000)).value_or(-1), 0);
  const auto rows = tools::ReadStatusCsv(c.out + "/status.csv");
  ASSERT_GE(rows.size(), 10u);
  EXPECT_GT(rows.back().at("learner_version"), rows[rows.size() / 3].at("learner_version")) << "kept training";
  EXPECT_LT(rows.back().at("min_actor_version"), 999990);
  for (pid_t p : c.all_pids) EXPECT_NE(::kill(p, 0), 0) << "pid " << p << " left behind";
}

}  // namespace
}  // namespace pse
