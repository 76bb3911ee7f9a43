// `pse up --secure` end to end: the cluster trains over DDS Security, and
// participants without credentials, with another CA's, or with a role whose
// grant forbids it, neither read the run nor change what its actors follow.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "core/config/config.h"
#include "core/file_io.h"
#include "core/http_get.h"
#include "core/process.h"
#include "core/security/roles.h"
#include "core/security/x509.h"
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

// bus_peer MODE… in the cluster's run; `security` = {dir, role, more flags…} or none.
Peer RunPeer(const Cluster& c, std::vector<std::string> mode, const std::vector<std::string>& security = {}) {
  const proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  std::vector<std::string> argv = {testing::BinaryPath("bus_peer")};
  argv.insert(argv.end(), mode.begin(), mode.end());
  argv.insert(argv.end(), {"--run", c.run, "--domain", std::to_string(config.bus().dds_domain())});
  if (!security.empty()) argv.insert(argv.end(), {"--security-dir", security[0], "--role", security[1]});
  argv.insert(argv.end(), security.begin() + std::min<size_t>(2, security.size()), security.end());  // e.g. --unchecked
  const testing::CommandOutcome outcome = testing::RunCommand(argv, milliseconds(40000));
  return {outcome.exit_code, outcome.output};
}

// Snapshots that reached `service` over the bus and its gate refused, for any reason.
double RefusedWeights(const Cluster& c, const std::string& service) {
  const uint16_t port = c.MetricsPort(service);
  if (port == 0) return -1;
  std::istringstream lines(HttpGet("127.0.0.1", port, "/metrics"));
  double sum = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("pse_bus_dropped_total{", 0) == 0 && line.find("topic=\"pse_weights\"") != std::string::npos) {
      sum += std::stod(line.substr(line.rfind(' ') + 1));
    }
  }
  return sum;
}

// The certificate serial a service's newest log says it joined with ("" if none yet).
std::string JoinedSerial(const Cluster& c, const std::string& service) {
  const auto log = c.logs.find(service);
  const std::string text = log == c.logs.end() ? "" : ReadWholeFile(log->second).value_or("");
  const size_t at = text.rfind("(certificate serial ");
  return at == std::string::npos ? "" : text.substr(at + 20, text.find(')', at) - at - 20);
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
  ASSERT_EQ(testing::RunPse({"security", "init", "--out", foreign, "--roles", "learner,robot", "--run", c.run}).exit_code, 0);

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

// Rotation, revocation and expiry in a running secure cluster (issue 31 item 4). The
// learner's identity is rotated and only the learner restarts: it takes its new
// certificate, and the actors that never restarted go on following it. Until the
// replaced certificate is revoked, its key (copied beforehand, as a thief would)
// still joins; after `--revoke-replaced`, an actor that restarts checks peers
// against the list and nothing the old identity publishes reaches it. An expired
// identity reaches no one at any time.
TEST(SecureClusterTest, RotatedIdentitiesAreTakenAtRestartAndRevokedOnesRefused) {
  Cluster c = testing::StartCluster("rotate", 150, "configs/tiny.pbtxt", {"--secure"});
  ASSERT_TRUE(c.WaitFor("learner v", milliseconds(40000))) << c.Output();
  ASSERT_TRUE(testing::WaitUntil([&] { c.Drain(milliseconds(200)); return c.HasCheckpointAtLeast(2); }, milliseconds(40000)))
      << c.Output();
  for (const char* actor : {"actor-0", "actor-1"}) {
    ASSERT_TRUE(testing::WaitUntil([&] { return Metric(c, actor, {"pse_policy_version"}) > 0; }, milliseconds(30000)))
        << actor << "\n" << c.Output();
  }
  const std::string material = c.out + "/security", stolen = c.out + "/stolen-security";
  std::filesystem::copy(material, stolen, std::filesystem::copy_options::recursive);
  const std::string old_serial = JoinedSerial(c, "learner");
  ASSERT_FALSE(old_serial.empty()) << "the learner's log names its certificate";

  const auto rotated =
      testing::RunPse({"security", "init", "--out", material, "--run", c.run, "--rotate", "--roles", "learner"});
  ASSERT_EQ(rotated.exit_code, 0) << rotated.output;
  EXPECT_NE(rotated.output.find("next restart"), std::string::npos) << rotated.output;
  // Not yet revoked: the old learner identity still joins, and what it publishes arrives (refused by the gate only).
  EXPECT_EQ(RunPeer(c, {"publish-weights", "999999", "20"}, {stolen, "learner", "--unchecked"}).exit_code, 0);
  EXPECT_GT(RefusedWeights(c, "actor-0"), 0) << "the stolen identity was still believed before revocation";

  // Only the learner restarts: it comes back with its new certificate, and the actors follow it.
  const double before = Metric(c, "learner", {"pse_learner_iteration"});
  ASSERT_EQ(::kill(c.pids.at("learner"), SIGKILL), 0);
  ASSERT_TRUE(testing::WaitUntil(
      [&] {
        c.Drain(milliseconds(200));
        const std::string serial = JoinedSerial(c, "learner");
        return !serial.empty() && serial != old_serial;
      },
      milliseconds(40000)))
      << c.Output();
  ASSERT_TRUE(testing::WaitUntil(
      [&] {
        c.Drain(milliseconds(200));
        return Metric(c, "actor-1", {"pse_policy_version"}) > before + 2 &&
               Metric(c, "actor-0", {"pse_policy_version"}) > before + 2;
      },
      milliseconds(60000)))
      << "actors with their old certificates follow the learner's new one\n" << c.Output();

  // An expired learner identity of this run's CA, presented as an outsider's stack would: Cyclone
  // refuses it (the peer cannot even join), and nothing it publishes reaches an actor.
  const std::string expired = c.out + "/expired-security";
  std::filesystem::copy(material, expired, std::filesystem::copy_options::recursive);
  const auto wall = std::chrono::system_clock::now();
  const security::Pem lapsed = security::IssueCertificate(
      {ReadWholeFile(material + "/ca.pem").value_or(""), ReadWholeFile(material + "/ca.key").value_or("")},
      security::SubjectForRole("learner"), {wall - std::chrono::hours(48), wall - std::chrono::hours(24)});
  WriteFileAtomically(expired + "/learner/identity.pem", lapsed.certificate);
  WriteFileAtomically(expired + "/learner/identity.key", lapsed.private_key);
  const double refused_before = RefusedWeights(c, "actor-1");
  const Peer outsider = RunPeer(c, {"publish-weights", "999999", "20"}, {expired, "learner", "--unchecked"});
  EXPECT_EQ(RefusedWeights(c, "actor-1"), refused_before) << "an expired identity reached an actor: " << outsider.output;
  const Peer checked = RunPeer(c, {"count-weights", "1"}, {expired, "learner"});
  EXPECT_NE(checked.output.find("expired"), std::string::npos) << checked.output;

  const auto revoked = testing::RunPse({"security", "init", "--out", material, "--revoke-replaced"});
  ASSERT_EQ(revoked.exit_code, 0) << revoked.output;
  EXPECT_NE(revoked.output.find("1 replaced certificate revoked"), std::string::npos) << revoked.output;
  // pse's own start check refuses the revoked identity by name.
  std::filesystem::copy_file(material + "/crl.pem", stolen + "/crl.pem");
  const Peer refused = RunPeer(c, {"count-weights", "1"}, {stolen, "learner"});
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.output.find("revoked"), std::string::npos) << refused.output;
  std::filesystem::remove(stolen + "/crl.pem");

  // actor-0 restarts after the revocation: it takes the list, follows the learner, and the
  // stolen identity's snapshots never reach it.
  const pid_t old_actor = c.pids.at("actor-0");
  ASSERT_EQ(::kill(old_actor, SIGKILL), 0);
  ASSERT_TRUE(testing::WaitUntil(
      [&] {
        c.Drain(milliseconds(200));
        return c.pids.at("actor-0") != old_actor && Metric(c, "actor-0", {"pse_policy_version"}) > before;
      },
      milliseconds(60000)))
      << c.Output();
  EXPECT_EQ(RunPeer(c, {"publish-weights", "999999", "20"}, {stolen, "learner", "--unchecked"}).exit_code, 0);
  EXPECT_EQ(RefusedWeights(c, "actor-0"), 0) << "nothing the revoked identity published arrived";
  EXPECT_LT(Metric(c, "actor-0", {"pse_policy_version"}), 999990);
  const double now = Metric(c, "actor-0", {"pse_policy_version"});
  EXPECT_TRUE(testing::WaitUntil([&] { return Metric(c, "actor-0", {"pse_policy_version"}) > now; }, milliseconds(20000)))
      << "actor-0 still follows the learner";
  c.up->Signal(SIGTERM);
  EXPECT_EQ(c.up->Wait(milliseconds(30000)).value_or(-1), 0);
  for (pid_t p : c.all_pids) EXPECT_NE(::kill(p, 0), 0) << "pid " << p << " left behind";
}

}  // namespace
}  // namespace pse
