// Bounded memory under load (issue 14, part 4): 16 actors that never wait for
// new weights flood one replay and one learner on the 2-core machine for two
// minutes. The replay's FIFO stays inside services.replay_max_bytes (the oldest
// chunks are dropped, counted), every service's resident memory stays under
// its Kubernetes memory limit (k8s/), and the learner keeps training.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/config/config.h"
#include "core/file_io.h"
#include "core/http_get.h"
#include "tests/util/test_util.h"
#include "tests/util/up_cluster.h"
#include "tools/status_csv.h"

namespace pse {
namespace {

using std::chrono::milliseconds;

constexpr int kActors = 16;
constexpr int kSeconds = 120;
// Below what 16 unpaced actors queue (5.4 MiB on one core once the chunks'
// simulator states lost their random stream's text), so the bound is tested.
constexpr uint64_t kReplayBytes = 2u << 20;
constexpr double kMiB = 1024.0 * 1024.0;
// The replay's resident memory beyond its store: code, the DDS reader queues
// (bus.stream_max_samples chunks per topic) and the allocator's slack.
constexpr double kReplayOverheadMiB = 40;  // 24 measured. Unbounded (4 GB), it held 26 MB and peaked at 72 MiB within 60 s.

// Memory limits of the Kubernetes manifests (k8s/30-*.yaml, 40-actor.yaml).
const std::map<std::string, double> kLimitMiB = {{"replay", 2048}, {"quantifier", 1024}, {"learner", 4096}, {"actor", 1024}};

std::string LoadConfig() {
  proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  config.mutable_services()->set_actor_credit(false);  // No flow control…
  config.mutable_services()->set_actor_rounds_per_version(0);  // …and never wait: as much data as they can make.
  config.mutable_services()->set_replay_max_bytes(kReplayBytes);
  const std::string path = ::testing::TempDir() + "/load-" + std::to_string(::getpid()) + ".pbtxt";
  WriteFileAtomically(path, config::EffectiveConfigText(config));
  return path;
}

double Scrape(uint16_t port, const std::string& series) {
  if (port == 0) return -1;
  return PrometheusValue(HttpGet("127.0.0.1", port, "/metrics"), series).value_or(-1);
}

std::string Role(const std::string& service) { return service.rfind("actor-", 0) == 0 ? "actor" : service; }

TEST(LoadTest, SixteenActorsKeepEveryServiceInsideItsMemoryBoundAndTheLearnerTraining) {
  testing::Cluster c = testing::StartCluster("load", kSeconds, LoadConfig(), {"--actors", std::to_string(kActors)});
  ASSERT_TRUE(c.WaitFor("learner v", milliseconds(60000))) << c.Output();
  std::vector<std::string> services = {"replay", "quantifier", "learner"};
  for (int i = 0; i < kActors; ++i) services.push_back("actor-" + std::to_string(i));
  std::map<std::string, double> peak_mib;
  double replay_stored_max = 0;
  int scrapes = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(kSeconds - 30);
  while (std::chrono::steady_clock::now() < until) {
    c.Drain(milliseconds(2000));
    const double stored = Scrape(c.MetricsPort("replay"), "pse_replay_size{unit=\"bytes\"}");
    replay_stored_max = std::max(replay_stored_max, stored);
    ++scrapes;
    for (const std::string& s : services) {
      peak_mib[s] = std::max(peak_mib[s], Scrape(c.MetricsPort(s), "pse_process_peak_resident_bytes") / kMiB);
    }
  }
  const double full = Scrape(c.MetricsPort("replay"), "pse_replay_dropped_total{reason=\"full\"}");
  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(120000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(20000)).value_or(-1), 0);

  EXPECT_GT(scrapes, 20);
  EXPECT_LE(replay_stored_max, static_cast<double>(kReplayBytes)) << "the FIFO passed services.replay_max_bytes";
  EXPECT_GT(full, 0) << "the load never reached the bound: the test did not test it";
  EXPECT_LT(peak_mib["replay"], kReplayBytes / kMiB + kReplayOverheadMiB)
      << "the replay's memory is not bounded by its store (" << full << " chunks went through the bound)";
  for (const auto& [service, mib] : peak_mib) {
    EXPECT_GT(mib, 0) << service << " never answered /metrics";
    EXPECT_LT(mib, kLimitMiB.at(Role(service))) << service << " peaked at " << mib << " MiB";
  }
  const auto rows = tools::ReadStatusCsv(c.out + "/status.csv");
  ASSERT_GE(rows.size(), 30u);
  EXPECT_GT(rows.back().at("learner_version"), rows[2 * rows.size() / 3].at("learner_version"))
      << "the learner stopped training in the last third";
  // For the README: what the run did.
  std::printf("load: %d actors, %d s: %.0f env steps/s at the end, learner v%.0f, replay stored at most %.1f MiB, "
              "%.0f chunks dropped as full; peak RSS MiB:",
              kActors, kSeconds, rows.back().at("steps_per_s"), rows.back().at("learner_version"),
              replay_stored_max / kMiB, full);
  for (const auto& [service, mib] : peak_mib) std::printf(" %s %.0f", service.c_str(), mib);
  std::printf("\n");
  for (pid_t p : c.all_pids) EXPECT_NE(::kill(p, 0), 0) << "pid " << p << " left behind";
}

}  // namespace
}  // namespace pse
