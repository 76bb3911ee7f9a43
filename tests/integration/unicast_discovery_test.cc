// The container DDS design on loopback: deploy/cyclonedds/compose.xml (and the
// Kubernetes ConfigMap built the same way) lists only the replay, quantifier
// and learner as unicast peers, and relies on those three learning each
// actor's address from the actor's own discovery message. Here the three
// services take participant indices 0–2 and the peer list names exactly their
// three discovery ports, so two replica actors (--index -1) are in nobody's
// list; the run must still train and the actors must get weights. (With the
// list pointing at other ports, nothing is discovered and this test fails.)
#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "core/config/config.h"
#include "core/file_io.h"
#include "core/http_get.h"
#include "core/process.h"
#include "tests/util/test_util.h"

namespace pse {
namespace {

using std::chrono::milliseconds;

// Cyclone's default port mapping: unicast discovery of participant i in domain d.
int DiscoveryPort(int domain, int participant) { return 7400 + 250 * domain + 10 + 2 * participant; }

// compose.xml on loopback, with the peers at the services' discovery ports and
// this process's participant index ("auto" for actors).
std::string LoopbackPeersConfig(int domain, const std::string& participant_index) {
  std::string xml = std::regex_replace(ReadWholeFile(testing::SourcePath("deploy/cyclonedds/compose.xml")).value_or(""), std::regex(R"(<NetworkInterface autodetermine="true"/>)"),
                                       R"(<NetworkInterface name="lo"/>)");
  xml = std::regex_replace(xml, std::regex("<ParticipantIndex>auto</ParticipantIndex>"),
                           "<ParticipantIndex>" + participant_index + "</ParticipantIndex>");
  int index = 0;
  for (const char* name : {"replay", "quantifier", "learner"}) {
    const std::string peer = "<Peer address=\"" + std::string(name) + "\"/>";
    const size_t at = xml.find(peer);
    EXPECT_NE(at, std::string::npos) << "compose.xml no longer lists " << name;
    if (at == std::string::npos) continue;
    xml.replace(at, peer.size(), "<Peer address=\"127.0.0.1:" + std::to_string(DiscoveryPort(domain, index++)) + "\"/>");
  }
  return xml;
}

struct Service {
  std::unique_ptr<ChildProcess> process;
  uint16_t port = 0;
};

TEST(UnicastDiscoveryTest, ActorsOutsideThePeerListAreFoundByTheServicesTheyList) {
  // Above HermeticBusOptions' domains (100–219): alone in its domain. The
  // services' indices are explicit, so a stranger there would make one fail
  // to start rather than shift the indices silently.
  const int domain = 220 + ::getpid() % 10;
  const std::string dir = ::testing::TempDir() + "/unicast-" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  config.mutable_bus()->set_dds_domain(static_cast<uint32_t>(domain));
  config.set_run_id("unicast");
  std::string text;
  google::protobuf::TextFormat::PrintToString(config, &text);
  std::ofstream(dir + "/run.pbtxt") << text;

  auto start = [&](const std::string& binary, const std::string& participant_index, std::vector<std::string> extra) {
    const std::string xml = dir + "/cyclonedds-" + participant_index + ".xml";
    std::ofstream(xml) << LoopbackPeersConfig(domain, participant_index);
    SpawnOptions spawn = SpawnOptions::CapturingStdout();
    spawn.extra_env = {"CYCLONEDDS_URI=file://" + xml};
    std::vector<std::string> argv = {testing::BinaryPath(binary), "--config", dir + "/run.pbtxt"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    Service s;
    s.process = std::make_unique<ChildProcess>(argv, spawn);
    std::string line;
    EXPECT_TRUE(s.process->WaitForLine("metrics_port=", milliseconds(20000), &line)) << binary;
    s.port = line.size() > 13 ? static_cast<uint16_t>(std::stoi(line.substr(13))) : 0;
    return s;
  };
  std::vector<Service> services;
  services.push_back(start("pse-replay", "0", {}));
  services.push_back(start("pse-quantifier", "1", {}));
  services.push_back(start("pse-learner", "2", {"--checkpoint-dir", dir + "/checkpoints"}));
  std::vector<Service> actors;
  for (const char* id : {"replica-a", "replica-b"}) actors.push_back(start("pse-actor", "auto", {"--index", "-1", "--id", id}));
  for (const auto& s : services) ASSERT_GT(s.port, 0);

  auto value = [](const Service& s, const std::string& series) {
    return PrometheusValue(HttpGet("127.0.0.1", s.port, "/metrics"), series).value_or(0);
  };
  const bool trained = testing::WaitUntil(
      [&] {
        return value(services[0], "pse_replay_inserts_total") > 0 && value(services[2], "pse_learner_iteration") >= 3 &&
               value(actors[0], "pse_policy_version") >= 1 && value(actors[1], "pse_policy_version") >= 1 &&
               value(services[1], "pse_quantifier_samples_total") > 0;
      },
      milliseconds(60000));
  EXPECT_TRUE(trained) << "replay inserts " << value(services[0], "pse_replay_inserts_total") << ", learner iteration "
                       << value(services[2], "pse_learner_iteration") << ", actor versions "
                       << value(actors[0], "pse_policy_version") << " and " << value(actors[1], "pse_policy_version")
                       << ", quantifier samples " << value(services[1], "pse_quantifier_samples_total");
  for (auto& a : actors) EXPECT_EQ(a.process->Stop(milliseconds(10000)), 0);
  for (auto& s : services) EXPECT_EQ(s.process->Stop(milliseconds(10000)), 0);
}

}  // namespace
}  // namespace pse
