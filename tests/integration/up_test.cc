// `pse up` end to end: a real cluster of child processes on the loopback bus.
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <thread>

#include "core/config/config.h"
#include "core/file_io.h"
#include "core/http_get.h"
#include "core/process.h"
#include "core/service.h"
#include "replay/table_log.h"
#include "tests/util/test_util.h"
#include "tests/util/up_cluster.h"
#include "tools/status_csv.h"

namespace pse {
namespace {

using testing::Cluster;
using testing::RestartCluster;
using testing::StartCluster;

using std::chrono::milliseconds;

using tools::ReadStatusCsv;

bool Alive(pid_t pid) { return ::kill(pid, 0) == 0; }

TEST(UpTest, ClusterTrainsPublishesSymmetryAndStopsEverything) {
  Cluster c = StartCluster("basic", 30);
  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(90000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(10000)).value_or(-1), 0) << c.Output();
  const auto rows = ReadStatusCsv(c.out + "/status.csv");
  ASSERT_GE(rows.size(), 5u) << c.Output();
  std::set<double> versions;
  for (const auto& r : rows) versions.insert(r.at("learner_version"));
  EXPECT_GE(versions.size(), 4u) << "the learner's version advanced at least 3 times";
  const auto& last = rows.back();
  EXPECT_GT(last.at("min_actor_version"), 0) << "every actor ran on a published version";
  const double d = last.at("D"), l1 = last.at("lambda_augment"), l2 = last.at("lambda_loss");
  EXPECT_GT(d, 0.0);
  EXPECT_LE(d, 1.0);
  const proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  // λ = D·exp(−βk) for some k between 0 and the learner's version (+ the status lag).
  const double k1 = -std::log(l1 / d) / config.symmetry().beta_augment();
  const double k2 = -std::log(l2 / d) / config.symmetry().beta_loss();
  EXPECT_GE(k1, -1e-6);
  EXPECT_LE(k1, last.at("learner_version") + 5);
  EXPECT_NEAR(k1, k2, 1.0) << "both schedules at the same learner iteration";
  EXPECT_EQ(last.at("replay_ok") + last.at("quantifier_ok") + last.at("learner_ok"), 3) << "every /metrics answered";
  EXPECT_EQ(last.at("actors_ok"), 2);
  // Flow control: the actors made what the learner trained on, not steps that went stale.
  EXPECT_LE(last.at("stale_share"), 0.1);
  EXPECT_GT(last.at("trained_steps"), 0.7 * last.at("env_steps")) << "most of the actors' steps were trained on";
  // The learner measured its mode every 5 versions (config.eval); the status line shows the newest.
  if (last.at("learner_version") >= 7) {  // Past the first evaluation, with a scrape's slack.
    EXPECT_GE(last.at("eval_version"), 5) << c.Output();
    EXPECT_EQ(std::fmod(last.at("eval_version"), 5.0), 0.0);
    EXPECT_GE(last.at("eval_success"), 0.0);
    EXPECT_LE(last.at("eval_success"), 1.0);
    EXPECT_NE(c.Output().find("| mode v"), std::string::npos) << c.Output();
  }
  ASSERT_EQ(c.all_pids.size(), 5u) << c.Output();
  for (pid_t p : c.all_pids) EXPECT_FALSE(Alive(p)) << "pid " << p << " left behind";
}

// --background-idle: the actors and the quantifier run as SCHED_IDLE, the
// learner and the replay as usual. Only the policies are checked: under a
// parallel test suite SCHED_IDLE actors may get no CPU to train with.
TEST(UpTest, BackgroundIdleRunsActorsAndQuantifierAsSchedIdle) {
  Cluster c = StartCluster("idle", 8, "configs/tiny.pbtxt", {"--background-idle"});
  ASSERT_TRUE(c.WaitFor("[up] started actor-1", milliseconds(30000))) << c.Output();
  for (const auto& [name, want] : std::map<std::string, int>{{"actor-0", SCHED_IDLE}, {"actor-1", SCHED_IDLE},
                                                              {"quantifier", SCHED_IDLE}, {"learner", SCHED_OTHER},
                                                              {"replay", SCHED_OTHER}}) {
    ASSERT_EQ(c.pids.count(name), 1u) << name << ": " << c.Output();
    const pid_t pid = c.pids.at(name);
    int policy = -1;
    // chrt sets the policy, then execs the service in place: once the
    // service's name shows, its policy is final (read after the name). Bounded.
    for (int i = 0; i < 100; ++i) {
      const std::string comm = ReadWholeFile("/proc/" + std::to_string(pid) + "/comm").value_or("");
      policy = ::sched_getscheduler(pid);
      if (comm.rfind("pse-", 0) == 0) break;
      std::this_thread::sleep_for(milliseconds(50));
    }
    EXPECT_EQ(policy, want) << name;
  }
  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(60000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(10000)).value_or(-1), 0) << c.Output();
  for (pid_t p : c.all_pids) EXPECT_FALSE(Alive(p)) << "pid " << p << " left behind";
}

// The run ends by itself once the learner has trained on its budget: the
// final weights checkpointed, every child stopped, exit 0; run again, it
// resumes past the budget and ends at once; a larger budget trains on.
TEST(UpTest, TheRunEndsWhenTheLearnerHasTrainedOnItsBudget) {
  const proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  const uint64_t round = config.env().num_envs() * config.mappo().rollout_steps();  // One batch: 50 steps.
  Cluster first = StartCluster("budget", 150, "configs/tiny.pbtxt", {"--steps", std::to_string(9 * round)});
  ASSERT_TRUE(first.WaitFor("[up] training done", milliseconds(120000))) << first.Output();
  ASSERT_TRUE(first.WaitFor("[up] done", milliseconds(30000))) << first.Output();
  EXPECT_EQ(first.up->Wait(milliseconds(10000)).value_or(-1), 0) << first.Output();
  const auto rows = ReadStatusCsv(first.out + "/status.csv");
  ASSERT_FALSE(rows.empty()) << first.Output();
  EXPECT_EQ(rows.back().at("learner_version"), 9) << first.Output();
  EXPECT_EQ(rows.back().at("learner_env_steps"), 9.0 * round);
  EXPECT_TRUE(std::filesystem::exists(first.out + "/checkpoints/ckpt-00000009.pb")) << "the final weights, checkpointed";
  EXPECT_NE(first.Output().find("(100% of 450 steps)"), std::string::npos) << first.Output();
  for (pid_t p : first.all_pids) EXPECT_FALSE(Alive(p)) << "pid " << p << " left behind";

  // The same folder again: the learner resumes at its budget and the run ends without an update.
  Cluster second = RestartCluster(first, 150, "configs/tiny.pbtxt", {"--steps", std::to_string(9 * round)});
  ASSERT_TRUE(second.WaitFor("[up] training done", milliseconds(60000))) << second.Output();
  EXPECT_EQ(second.up->Wait(milliseconds(30000)).value_or(-1), 0) << second.Output();
  EXPECT_EQ(ReadStatusCsv(second.out + "/status.csv").back().at("learner_version"), 9) << second.Output();
  // A larger budget: it trains on from there.
  Cluster third = RestartCluster(first, 150, "configs/tiny.pbtxt", {"--steps", std::to_string(13 * round)});
  ASSERT_TRUE(third.WaitFor("[up] training done", milliseconds(120000))) << third.Output();
  EXPECT_EQ(third.up->Wait(milliseconds(30000)).value_or(-1), 0) << third.Output();
  const auto resumed = ReadStatusCsv(third.out + "/status.csv");
  EXPECT_EQ(resumed.back().at("learner_version"), 13) << third.Output();
  EXPECT_EQ(resumed.back().at("learner_env_steps"), 13.0 * round);

  // Another run id in the same folder: its learner refuses the checkpoints there and cannot start.
  // pse up backs off and gives up on it after five quick failures instead of restarting it forever.
  Cluster foreign = RestartCluster(first, 150, "configs/tiny.pbtxt", {"--run", "someone-else"});
  ASSERT_TRUE(foreign.WaitFor("[up] stopping the run", milliseconds(90000))) << foreign.Output();
  EXPECT_EQ(foreign.up->Wait(milliseconds(30000)).value_or(-1), 1) << foreign.Output();
  const std::string said = foreign.Output();
  EXPECT_NE(said.find("learner failed 5 times in a row the same way"), std::string::npos) << said;
  EXPECT_NE(said.find("belongs to run"), std::string::npos) << "the learner's own words: " << said;
  EXPECT_NE(said.find("pse up --run"), std::string::npos) << "what to do: " << said;
  EXPECT_NE(said.find("restarting learner in 2.0 s"), std::string::npos) << "backed off: " << said;
  for (pid_t p : foreign.all_pids) EXPECT_FALSE(Alive(p)) << "pid " << p << " left behind";

  // The same with a learner group, which re-forms whole when a rank dies: backed off and given up on too.
  Cluster group = RestartCluster(first, 150, "configs/tiny.pbtxt", {"--run", "someone-else", "--learners", "2"});
  ASSERT_TRUE(group.WaitFor("[up] stopping the run", milliseconds(120000))) << group.Output();
  EXPECT_EQ(group.up->Wait(milliseconds(30000)).value_or(-1), 1) << group.Output();
  const std::string group_said = group.Output();
  EXPECT_NE(group_said.find("failed 5 times in a row the same way"), std::string::npos) << group_said;
  EXPECT_NE(group_said.find("restarting all 2 ranks from the newest checkpoint in 2.0 s"), std::string::npos)
      << "backed off: " << group_said;
  for (pid_t p : group.all_pids) EXPECT_FALSE(Alive(p)) << "pid " << p << " left behind";
}

TEST(UpTest, KilledLearnerResumesFromItsCheckpointAndKilledActorsAreRestarted) {
  Cluster c = StartCluster("kill", 40);
  ASSERT_TRUE(c.WaitFor("learner v", milliseconds(30000))) << c.Output();
  // Wait until a checkpoint exists, then SIGKILL the learner.
  ASSERT_TRUE(testing::WaitUntil([&] { return c.HasCheckpointAtLeast(4); },
                                 milliseconds(30000)));
  const pid_t learner = c.pids.at("learner");
  ASSERT_EQ(::kill(learner, SIGKILL), 0);
  ASSERT_TRUE(c.WaitFor("restarting learner from its newest checkpoint", milliseconds(10000))) << c.Output();
  const pid_t actor = c.pids.at("actor-1");
  ASSERT_EQ(::kill(actor, SIGKILL), 0);
  ASSERT_TRUE(c.WaitFor("restarting actor-1", milliseconds(10000))) << c.Output();
  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(90000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(10000)).value_or(-1), 0);
  // The restarted learner resumed at a version ≥ the checkpoint's.
  std::smatch m;
  const std::string s = ReadWholeFile(c.out + "/logs/learner.1.log").value_or("");
  ASSERT_TRUE(std::regex_search(s, m, std::regex(R"(resumed from .*ckpt-(\d+)\.pb at version (\d+))"))) << s;
  EXPECT_GE(std::stoi(m[2]), 4);
  EXPECT_EQ(std::stoi(m[1]), std::stoi(m[2]));
  // While the learner was away the actors waited (their credit covers only what it will train on) and
  // stepped again once it was back; what they made was trained on, not dropped.
  const auto rows = ReadStatusCsv(c.out + "/status.csv");
  ASSERT_GE(rows.size(), 10u);
  EXPECT_GT(rows.back().at("learner_version"), std::stod(m[2]));
  EXPECT_GT(rows.back().at("env_steps"), rows[rows.size() - 4].at("env_steps")) << "actors step again";
  EXPECT_GT(rows.back().at("trained_steps"), rows[rows.size() - 4].at("trained_steps")) << "and the learner trains";
  EXPECT_LE(rows.back().at("stale_share"), 0.1);
  EXPECT_GT(rows.back().at("actor_wait_s"), 0) << "the wait is visible";
  // Where the learner's time went: shares of the time between readings, none across the restart.
  double updating = 0;
  size_t with_shares = 0;
  for (const auto& row : rows) {
    if (!row.count("learner_wait_share")) continue;
    ++with_shares;
    EXPECT_LE(row.at("learner_wait_share") + row.at("learner_update_share"), 1 + 1e-9);
    updating = std::max(updating, row.at("learner_update_share"));
  }
  EXPECT_GE(2 * with_shares, rows.size()) << "only rows while no learner answered lack them";
  EXPECT_GT(updating, 0.05) << "the learner's updates show in the rows";
  for (pid_t p : c.all_pids) EXPECT_FALSE(Alive(p)) << "pid " << p << " left behind";
}

TEST(UpTest, QmixTrainsFromTheReplayTableAndAKilledLearnerAndReplayResumeFromTheirSaves) {
  Cluster c = StartCluster("qmix", 45, "configs/tiny_qmix.pbtxt");
  ASSERT_TRUE(c.WaitFor("learner v", milliseconds(30000))) << c.Output();
  ASSERT_TRUE(testing::WaitUntil([&] { return c.HasCheckpointAtLeast(8); },
                                 milliseconds(40000)))
      << c.Output();
  ASSERT_EQ(::kill(c.pids.at("learner"), SIGKILL), 0);
  ASSERT_TRUE(c.WaitFor("restarting learner from its newest checkpoint", milliseconds(10000))) << c.Output();
  // Bad off-policy input: episodes with NaN, of another task, cut short, and a request for 10⁶ episodes.
  const proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny_qmix.pbtxt"));
  ChildProcess peer({testing::BinaryPath("bus_peer"), "bad-episodes", "10", "--run", c.run, "--domain",
                     std::to_string(config.bus().dds_domain())},
                    SpawnOptions::CapturingStdout());
  EXPECT_EQ(peer.Wait(milliseconds(30000)).value_or(-1), 0);
  const uint16_t port = MetricsPortFromLog(c.out + "/logs/replay.log");
  ASSERT_GT(port, 0);
  const std::string body = HttpGet("127.0.0.1", port, "/metrics");
  for (const char* reason : {"non_finite", "unknown_task", "not_an_episode"}) {
    EXPECT_GT(PrometheusValue(body, std::string("pse_replay_dropped_total{reason=\"") + reason + "\"}").value_or(0), 0)
        << reason << "\n" << body;
  }
  EXPECT_GT(PrometheusValue(body, "pse_replay_requests_refused_total").value_or(0), 0) << body;
  const double stored = PrometheusValue(body, "pse_replay_size{unit=\"chunks\"}").value_or(0);
  EXPECT_GE(stored, 4) << "the table kept what it had accepted";
  // The replay, SIGKILLed after a save of its table, comes back with at least what that save held.
  const std::string replay_log_path = c.out + "/logs/replay.log";
  const auto last_save = [&] { return replay::LastSavedEpisodes(ReadWholeFile(replay_log_path).value_or("")); };
  ASSERT_TRUE(testing::WaitUntil([&] { return last_save() >= 4; }, milliseconds(20000)))
      << ReadWholeFile(replay_log_path).value_or("");
  const int saved_episodes = last_save();
  ASSERT_EQ(::kill(c.pids.at("replay"), SIGKILL), 0);
  ASSERT_TRUE(c.WaitFor("restarting replay", milliseconds(10000))) << c.Output();
  const auto resumed = [&] { return replay::ResumedEpisodes(ReadWholeFile(c.out + "/logs/replay.1.log").value_or("")); };
  ASSERT_TRUE(testing::WaitUntil([&] { return resumed() >= 0; }, milliseconds(20000)))
      << ReadWholeFile(c.out + "/logs/replay.1.log").value_or("") << c.Output();
  EXPECT_GE(resumed(), saved_episodes) << "the restarted table holds what the last save held";
  const double version_at_restart = ReadStatusCsv(c.out + "/status.csv").back().at("learner_version");
  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(90000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(10000)).value_or(-1), 0);
  const std::string output = c.Output();
  int exits = 0;
  for (size_t at = output.find("exited with status"); at != std::string::npos; at = output.find("exited with status", at + 1)) {
    ++exits;
  }
  EXPECT_EQ(exits, 2) << "only the killed learner and the killed replay exited:\n" << output;
  std::smatch m;
  const std::string log = ReadWholeFile(c.out + "/logs/learner.1.log").value_or("");
  ASSERT_TRUE(std::regex_search(log, m, std::regex(R"(resumed from .*ckpt-(\d+)\.pb at version (\d+))"))) << log;
  EXPECT_GE(std::stoi(m[2]), 8);
  const auto rows = ReadStatusCsv(c.out + "/status.csv");
  ASSERT_GE(rows.size(), 10u);
  EXPECT_GT(rows.back().at("learner_version"), std::stod(m[2])) << "the resumed learner trained on";
  EXPECT_GT(rows.back().at("learner_version"), version_at_restart) << "sampling went on from the restored table";
  EXPECT_GE(rows.back().at("replay_chunks"), 4) << "the replay table holds episodes";
  EXPECT_GT(rows.back().at("min_actor_version"), 0);
  EXPECT_GT(rows.back().at("D"), 0) << "the quantifier measured D on the actors' episodes";
  const std::string replay_log = ReadWholeFile(c.out + "/logs/replay.log").value_or("");
  EXPECT_NE(replay_log.find("off-policy learners"), std::string::npos) << replay_log;
  EXPECT_EQ(replay_log.find("from 'actor-"), std::string::npos) << "the actors' episodes are whole: " << replay_log;
  for (pid_t p : c.all_pids) EXPECT_FALSE(Alive(p)) << "pid " << p << " left behind";
}

TEST(UpTest, MalformedAndForeignMessagesOnEveryTopicAreCountedAndTheRunGoesOn) {
  Cluster c = StartCluster("inject", 30);
  ASSERT_TRUE(c.WaitFor("learner v", milliseconds(30000))) << c.Output();
  const proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  std::vector<std::unique_ptr<ChildProcess>> injectors;
  for (const char* topic : {"pse_trajectories", "pse_sample_requests", "pse_sample_batches", "pse_weights", "pse_symmetry"}) {
    injectors.push_back(std::make_unique<ChildProcess>(
        std::vector<std::string>{testing::BinaryPath("bus_peer"), "inject", topic, "30", "--run", c.run, "--domain",
                                 std::to_string(config.bus().dds_domain())},
        SpawnOptions::CapturingStdout()));
  }
  // And an off-policy learner's request (10⁶ whole episodes), beside bad episodes: this on-policy replay
  // refuses the request by name, counted.
  injectors.push_back(std::make_unique<ChildProcess>(
      std::vector<std::string>{testing::BinaryPath("bus_peer"), "bad-episodes", "10", "--run", c.run, "--domain",
                               std::to_string(config.bus().dds_domain())},
      SpawnOptions::CapturingStdout()));
  for (auto& i : injectors) EXPECT_EQ(i->Wait(milliseconds(30000)).value_or(-1), 0);
  // The replay service saw the junk on the topics it reads, counted by reason.
  const std::string replay_log = c.out + "/logs/replay.log";
  const uint16_t port = MetricsPortFromLog(replay_log);
  ASSERT_GT(port, 0);
  const std::string body = HttpGet("127.0.0.1", port, "/metrics");
  EXPECT_GT(PrometheusValue(body, "pse_bus_dropped_total{topic=\"pse_trajectories\",reason=\"parse_error\"}").value_or(0), 0) << body;
  EXPECT_GT(PrometheusValue(body, "pse_bus_dropped_total{topic=\"pse_trajectories\",reason=\"wrong_type\"}").value_or(0), 0);
  EXPECT_GT(PrometheusValue(body, "pse_bus_dropped_total{topic=\"pse_sample_requests\",reason=\"parse_error\"}").value_or(0), 0);
  EXPECT_GT(PrometheusValue(body, "pse_replay_requests_refused_total").value_or(0), 0) << body;
  EXPECT_NE(ReadWholeFile(replay_log).value_or("").find("asks for 1000000 whole episodes, as an off-policy learner"),
            std::string::npos);
  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(90000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(10000)).value_or(-1), 0) << c.Output();
  const auto rows = ReadStatusCsv(c.out + "/status.csv");
  ASSERT_GE(rows.size(), 3u);
  EXPECT_EQ(rows.back().at("learner_ok") + rows.back().at("replay_ok") + rows.back().at("quantifier_ok"), 3);
  EXPECT_GT(rows.back().at("learner_version"), rows[rows.size() / 2].at("learner_version")) << "training went on";
  EXPECT_EQ(c.Output().find("exited with status"), std::string::npos) << "no service died:\n" << c.Output();
}

// Issue 14's attack: a participant nobody configured copies the learner's
// snapshot off the topic and republishes it with version 999999. Actors
// refuse it (counted), keep the learner's versions and keep stepping.
TEST(UpTest, AForgedWeightsVersionIsRefusedCountedAndActorsKeepTheLearnersVersions) {
  Cluster c = StartCluster("forge", 45);
  ASSERT_TRUE(c.WaitFor("learner v", milliseconds(40000))) << c.Output();
  // The attack is on running actors: each first follows the learner (a forged
  // snapshot that arrives before any real one is taken; see rollout/weights_gate.h).
  for (const char* actor : {"actor-0.log", "actor-1.log"}) {
    ASSERT_TRUE(testing::WaitUntil(
        [&] {
          const uint16_t port = MetricsPortFromLog(c.out + "/logs/" + actor);
          return port > 0 && PrometheusValue(HttpGet("127.0.0.1", port, "/metrics"), "pse_policy_version").value_or(0) > 0;
        },
        milliseconds(30000)))
        << actor << " never ran a learner version\n" << c.Output();
  }
  const proto::ExperimentConfig config = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  // bus_peer's forgery `mode`, as a stranger on this run's bus would send it; its exit status.
  auto forge = [&](const std::string& mode, const std::string& version, const std::string& copies) {
    ChildProcess peer({testing::BinaryPath("bus_peer"), mode, version, copies, "--run", c.run, "--domain",
                       std::to_string(config.bus().dds_domain())},
                      SpawnOptions::CapturingStdout());
    return peer.Wait(milliseconds(40000)).value_or(-1);
  };
  // `pse status` started just before a forgery and listening through it: it must
  // report the learner's version and name what it refused. It joins first, so the
  // learner's snapshot is the first it hears (a gate takes the first snapshot it hears).
  auto status_through = [&](const std::string& mode, const std::string& version) {
    ChildProcess status({testing::BinaryPath("pse"), "status", "--config", testing::SourcePath("configs/tiny.pbtxt"),
                         "--run", c.run, "--wait", "20", "--listen", "10"},
                        SpawnOptions::CapturingStdout());
    std::this_thread::sleep_for(milliseconds(2000));
    EXPECT_EQ(forge(mode, version, "20"), 0);
    EXPECT_EQ(status.Wait(milliseconds(30000)).value_or(-1), 0);
    std::string said, line;
    while (status.ReadLine(&line, milliseconds(1000))) said += line + "\n";
    std::smatch m;
    EXPECT_TRUE(std::regex_search(said, m, std::regex(R"(learner version (\d+))"))) << said;
    if (!m.empty()) {
      EXPECT_GT(std::stoll(m[1]), 7) << said;
      EXPECT_LT(std::stoll(m[1]), 999999) << said;
    }
    return said;
  };
  const std::string status_version = status_through("forge-weights", "999999");
  EXPECT_NE(status_version.find("weights refused"), std::string::npos) << status_version;
  EXPECT_NE(status_version.find("version_jump"), std::string::npos) << status_version;
  for (const char* actor : {"actor-0.log", "actor-1.log"}) {
    const uint16_t port = MetricsPortFromLog(c.out + "/logs/" + actor);
    ASSERT_GT(port, 0);
    const std::string body = HttpGet("127.0.0.1", port, "/metrics");
    EXPECT_GT(PrometheusValue(body, "pse_bus_dropped_total{topic=\"pse_weights\",reason=\"version_jump\"}").value_or(0), 0)
        << actor << "\n" << body;
    EXPECT_LT(PrometheusValue(body, "pse_policy_version").value_or(1e9), 999999) << actor;
    EXPECT_LT(PrometheusValue(body, "pse_policy_lag").value_or(1e9), 100) << actor << ": the forged version is not 'seen'";
  }
  // The quantifier, whose λ follows the learner's version, refuses it the same way.
  const std::string quantifier = HttpGet("127.0.0.1", c.MetricsPort("quantifier"), "/metrics");
  EXPECT_GT(PrometheusValue(quantifier, "pse_bus_dropped_total{topic=\"pse_weights\",reason=\"version_jump\"}").value_or(0), 0)
      << quantifier;
  // A later epoch that "began" an hour from now, version 7, twenty times over two
  // seconds: refused, not followed. An actor takes only the newest snapshot at each
  // poll, so a copy that the learner's next version overtakes before the poll is
  // never seen (on a loaded CI machine three copies all were, once).
  const std::string status_epoch = status_through("forge-epoch", "7");
  EXPECT_NE(status_epoch.find("future_epoch"), std::string::npos) << status_epoch;
  for (const char* actor : {"actor-0.log", "actor-1.log"}) {
    const uint16_t port = MetricsPortFromLog(c.out + "/logs/" + actor);
    ASSERT_TRUE(testing::WaitUntil(
        [&] {
          return PrometheusValue(HttpGet("127.0.0.1", port, "/metrics"),
                                 "pse_bus_dropped_total{topic=\"pse_weights\",reason=\"future_epoch\"}")
                     .value_or(0) > 0;
        },
        milliseconds(10000)))
        << actor << " did not refuse the future epoch";
    EXPECT_GT(PrometheusValue(HttpGet("127.0.0.1", port, "/metrics"), "pse_policy_version").value_or(0), 7) << actor;
  }
  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(90000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(10000)).value_or(-1), 0);
  const auto rows = ReadStatusCsv(c.out + "/status.csv");
  ASSERT_GE(rows.size(), 10u);
  EXPECT_LT(rows.back().at("min_actor_version"), 999999);
  EXPECT_GT(rows.back().at("min_actor_version"), rows[rows.size() / 2].at("min_actor_version") - 1)
      << "actors went on following the learner";
  // Actors kept stepping, and the learner training, after the forgery (the last third of the run).
  const auto& at_two_thirds = rows[rows.size() - rows.size() / 3 - 1];
  EXPECT_GT(rows.back().at("env_steps"), at_two_thirds.at("env_steps")) << c.Output();
  EXPECT_GT(rows.back().at("learner_version"), at_two_thirds.at("learner_version")) << c.Output();
  for (pid_t p : c.all_pids) EXPECT_FALSE(Alive(p)) << "pid " << p << " left behind";
}

// Each rank's (version, weights checksum) from its /metrics, or nullopt.
std::optional<std::pair<double, double>> RankState(const Cluster& c, const std::string& log) {
  const uint16_t port = MetricsPortFromLog(c.out + "/logs/" + log);
  if (port == 0) return std::nullopt;
  const std::string body = HttpGet("127.0.0.1", port, "/metrics");
  const auto version = PrometheusValue(body, "pse_learner_iteration");
  const auto checksum = PrometheusValue(body, "pse_learner_weights_checksum");
  if (!version || !checksum) return std::nullopt;
  return std::make_pair(*version, *checksum);
}

// Two learner ranks over c10d Gloo: they train, hold identical weights, and
// re-form from rank 0's checkpoint when rank 1 is killed.
TEST(UpTest, TwoDataParallelLearnersAgreeAndReformWhenARankDies) {
  Cluster c = StartCluster("ranks", 45, "configs/tiny.pbtxt", {"--learners", "2"});
  ASSERT_TRUE(c.WaitFor("learner v", milliseconds(40000))) << c.Output();
  ASSERT_TRUE(testing::WaitUntil([&] { return c.HasCheckpointAtLeast(4); },
                                 milliseconds(40000)))
      << c.Output();
  // Scraped at the same version, the two ranks' weights are the same. (A
  // scrape can fall between a rank's two gauges; ranks that diverged never
  // agree again, so agreement must win by far.)
  int agree = 0, differ = 0;
  testing::WaitUntil(
      [&] {
        const auto a = RankState(c, "learner-0.log"), b = RankState(c, "learner-1.log");
        if (a && b && a->first == b->first && a->first > 0) ++(a->second == b->second ? agree : differ);
        return agree >= 5;
      },
      milliseconds(20000));
  EXPECT_GE(agree, 5) << c.Output();
  EXPECT_LE(differ, 1) << "the ranks' weights differ at equal versions";
  ASSERT_EQ(::kill(c.pids.at("learner-1"), SIGKILL), 0);
  ASSERT_TRUE(c.WaitFor("learner group lost learner-1", milliseconds(15000))) << c.Output();
  ASSERT_TRUE(c.WaitFor("[up] done", milliseconds(120000))) << c.Output();
  EXPECT_EQ(c.up->Wait(milliseconds(10000)).value_or(-1), 0) << c.Output();
  std::smatch m;
  const std::string rank0 = ReadWholeFile(c.out + "/logs/learner-0.1.log").value_or("");
  ASSERT_TRUE(std::regex_search(rank0, m, std::regex(R"(resumed from .*ckpt-(\d+)\.pb at version (\d+))"))) << rank0;
  const int resumed = std::stoi(m[2]);
  EXPECT_GE(resumed, 4);
  const std::string rank1 = ReadWholeFile(c.out + "/logs/learner-1.1.log").value_or("");
  EXPECT_NE(rank1.find("rank 1 of 2 holds rank 0's state at version " + std::to_string(resumed)), std::string::npos) << rank1;
  const auto rows = ReadStatusCsv(c.out + "/status.csv");
  ASSERT_GE(rows.size(), 10u);
  EXPECT_GT(rows.back().at("learner_version"), resumed) << "the re-formed group trained on\n" << c.Output();
  EXPECT_EQ(rows.back().at("learner_ok"), 1) << c.Output();
  EXPECT_NE(c.Output().find("(2 ranks, weights agree)"), std::string::npos) << c.Output();
  for (pid_t p : c.all_pids) EXPECT_FALSE(Alive(p)) << "pid " << p << " left behind";
}

}  // namespace
}  // namespace pse
