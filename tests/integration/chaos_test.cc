// A chaos run that loses nothing (issue 14, part 2): `pse chaos` SIGKILLs
// every kind of service for two minutes and the invariants hold; a learner
// killed in the middle of writing a checkpoint resumes from the one before,
// naming the one it skipped; and `pse soak` reports every service's vitals.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <regex>

#include "core/file_io.h"
#include "tests/util/test_util.h"
#include "tests/util/up_cluster.h"

namespace pse {
namespace {

using std::chrono::milliseconds;

TEST(ChaosTest, TwoMinutesOfKillsKeepEveryInvariant) {
  const std::string out = ::testing::TempDir() + "/chaos-" + std::to_string(::getpid());
  const testing::CommandOutcome chaos =
      testing::RunPse({"chaos", "--config", testing::SourcePath("configs/tiny.pbtxt"), "--minutes", "2", "--actors",
                       "3", "--seed", "7", "--mean-interval", "12", "--out", out},
                      milliseconds(300000));
  const std::string json = testing::LastLine(chaos.output);
  EXPECT_EQ(chaos.exit_code, 0) << chaos.output;
  EXPECT_NE(json.find("\"invariants_hold\": true"), std::string::npos) << chaos.output;
  EXPECT_NE(json.find("\"all_services_healthy\": true"), std::string::npos) << json;
  for (const char* role : {"\"actor\": ", "\"learner\": ", "\"quantifier\": ", "\"replay\": "}) {
    const size_t kills = json.find("\"kills\": {");
    ASSERT_NE(kills, std::string::npos) << json;
    EXPECT_NE(json.substr(kills, json.find('}', kills) - kills).find(role), std::string::npos)
        << role << "was never killed: " << json;
  }
  EXPECT_NE(json.find("\"restarts_resumed\": true"), std::string::npos) << json;
  EXPECT_LE(testing::JsonNumber(json, "max_version_backwards"), 3) << json;
  EXPECT_GT(testing::JsonNumber(json, "final_version"), 0) << json;
  EXPECT_EQ(testing::JsonNumber(json, "unreadable"), 0) << json;
  EXPECT_NE(json.find("\"balanced_every_scrape\": true"), std::string::npos) << json;
  EXPECT_GT(testing::JsonNumber(json, "scrapes"), 60) << json;
  EXPECT_EQ(testing::JsonNumber(json, "received"), testing::JsonNumber(json, "accounted")) << json;
  EXPECT_EQ(testing::JsonNumber(json, "processes_left_behind"), 0) << json;
  EXPECT_GT(testing::JsonNumber(json, "replay"), 0) << "peak RSS per service: " << json;
}

// The same for QMIX (issue 31 item 2): the off-policy replay's episode ledger
// balances, and every restarted replay comes back with its last save's table.
TEST(ChaosTest, OffPolicyKillsKeepTheLedgerAndTheTable) {
  const std::string out = ::testing::TempDir() + "/chaos-qmix-" + std::to_string(::getpid());
  const testing::CommandOutcome chaos =
      testing::RunPse({"chaos", "--config", testing::SourcePath("configs/tiny_qmix.pbtxt"), "--minutes", "1.5",
                       "--actors", "2", "--seed", "5", "--mean-interval", "10", "--out", out},
                      milliseconds(300000));
  const std::string json = testing::LastLine(chaos.output);
  EXPECT_EQ(chaos.exit_code, 0) << chaos.output;
  EXPECT_NE(json.find("\"invariants_hold\": true"), std::string::npos) << chaos.output;
  const size_t kills = json.find("\"kills\": {");
  ASSERT_NE(kills, std::string::npos) << json;
  for (const char* role : {"\"learner\": ", "\"replay\": "}) {
    EXPECT_NE(json.substr(kills, json.find('}', kills) - kills).find(role), std::string::npos)
        << role << "was never killed: " << json;
  }
  EXPECT_NE(json.find("\"balanced_every_scrape\": true"), std::string::npos) << json;
  EXPECT_GT(testing::JsonNumber(json, "scrapes"), 40) << json;
  EXPECT_GT(testing::JsonNumber(json, "received"), 0) << json;
  EXPECT_EQ(testing::JsonNumber(json, "received"), testing::JsonNumber(json, "accounted")) << json;
  EXPECT_GE(testing::JsonNumber(json, "restarts_after_a_save"), 1) << "a replay was killed after it saved: " << json;
  EXPECT_NE(json.find("\"kept_every_save\": true"), std::string::npos) << json;
  EXPECT_NE(json.find("\"restarts_resumed\": true"), std::string::npos) << json;
  EXPECT_EQ(testing::JsonNumber(json, "processes_left_behind"), 0) << json;
}

// Waits until the service log `name` matches `pattern`, reading pse up's
// output meanwhile; *text holds the log (matched into *m, which refers to it).
bool WaitForLogLine(testing::Cluster& c, const std::string& name, const std::regex& pattern, std::string* text,
                    std::smatch* m, milliseconds timeout) {
  return testing::WaitUntil(
      [&] {
        c.Drain(milliseconds(100));
        *text = ReadWholeFile(c.out + "/logs/" + name).value_or("");
        return std::regex_search(*text, *m, pattern);
      },
      timeout);
}

// pse soak's mechanics on a short run (issue 31 item 6; the 30-minute soak is
// in docs/operations.md): every service sampled, none restarted, threads and
// fds held, DDS endpoints the same at the end, nothing left behind. The RSS
// slope bound is lifted: a minute says nothing about an hour.
TEST(SoakTest, AShortRunReportsEveryServicesVitalsWithinBounds) {
  const std::string out = ::testing::TempDir() + "/soak-" + std::to_string(::getpid());
  const testing::CommandOutcome soak =
      testing::RunPse({"soak", "--config", testing::SourcePath("configs/tiny.pbtxt"), "--minutes", "1.2", "--actors",
                       "2", "--sample-every", "3", "--warmup-minutes", "0.5", "--rss-slope-bound", "1e9", "--out", out},
                      milliseconds(200000));
  const std::string json = testing::LastLine(soak.output);
  EXPECT_EQ(soak.exit_code, 0) << soak.output;
  EXPECT_NE(json.find("\"bounds_hold\": true"), std::string::npos) << soak.output;
  for (const char* service : {"replay", "quantifier", "learner", "actor-0", "actor-1"}) {
    std::smatch m;
    const std::regex row("\"" + std::string(service) +
                         R"(": \{"within_bounds": true, "restarts": 0, "samples": (\d+), .*?"threads": \[(\d+), (\d+)\], )"
                         R"("open_fds": \[(\d+), \d+\], "dds_endpoints": \[(\d+), (\d+)\]\})");
    ASSERT_TRUE(std::regex_search(json, m, row)) << service << ": " << json;
    EXPECT_GE(std::stoi(m[1]), 8) << service << ": a sample every 3 s for 40 s";
    EXPECT_GE(std::stoi(m[2]), 2) << service;
    EXPECT_GE(std::stoi(m[4]), 4) << service;
    EXPECT_GE(std::stoi(m[5]), 2) << service << " holds DDS readers and writers";
    EXPECT_EQ(m[5], m[6]) << service;
  }
  EXPECT_EQ(testing::JsonNumber(json, "processes_left_behind"), 0) << json;
  const std::string csv = ReadWholeFile(out + "/vitals.csv").value_or("");
  EXPECT_EQ(csv.rfind("t_s,service,rss_mib,threads,open_fds,dds_endpoints\n", 0), 0u) << csv.substr(0, 200);
  EXPECT_NE(csv.find(",learner,"), std::string::npos);
}

TEST(ChaosTest, LearnerKilledMidCheckpointResumesFromThePreviousOne) {
  // Inherited by pse up and its learner: checkpoints 2 and 4 are written
  // whole (tiny.pbtxt checkpoints every 2 iterations), 6 stops halfway.
  ::setenv("PSE_TEST_CHECKPOINT_PAUSE_MS", "4000", 1);
  ::setenv("PSE_TEST_CHECKPOINT_PAUSE_FROM", "6", 1);
  testing::Cluster c = testing::StartCluster("ckptkill", 45);
  ::unsetenv("PSE_TEST_CHECKPOINT_PAUSE_MS");
  ::unsetenv("PSE_TEST_CHECKPOINT_PAUSE_FROM");
  std::smatch m;
  std::string log;
  ASSERT_TRUE(WaitForLogLine(c, "learner.log", std::regex(R"(paused mid-write of (\S+ckpt-(\d+)\.pb))"), &log, &m,
                             milliseconds(60000)))
      << c.Output();
  const std::string cut = m[1];
  const int cut_iteration = std::stoi(m[2]);
  ASSERT_EQ(::kill(c.pids.at("learner"), SIGKILL), 0);
  ASSERT_TRUE(c.WaitFor("restarting learner from its newest checkpoint", milliseconds(10000))) << c.Output();
  std::string restarted;
  ASSERT_TRUE(WaitForLogLine(c, "learner.1.log", std::regex(R"(resumed from \S+ckpt-(\d+)\.pb at version (\d+))"),
                             &restarted, &m, milliseconds(30000)))
      << restarted;
  EXPECT_LT(std::stoi(m[1]), cut_iteration) << "resumed from the checkpoint before the cut one";
  EXPECT_NE(restarted.find("skipped " + cut + ".tmp: a write that did not finish"), std::string::npos) << restarted;
  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(90000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(10000)).value_or(-1), 0);
  for (pid_t p : c.all_pids) EXPECT_NE(::kill(p, 0), 0) << "pid " << p << " left behind";
}

}  // namespace
}  // namespace pse
