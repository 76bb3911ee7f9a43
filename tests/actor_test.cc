// The actor loop with in-memory fakes for the weights topic and the chunk stream.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <thread>

#include "actor/actor_loop.h"
#include "core/error.h"
#include "rollout/policy_eval.h"
#include "replay/chunk_check.h"
#include "sim/make_env.h"
#include "tests/util/fake_weights.h"
#include "tests/util/messages.h"
#include "tests/util/test_util.h"

namespace pse::actor {
namespace {

class FakeSink : public ChunkSink {
 public:
  bool Send(const proto::TrajectoryChunk& chunk) override {
    chunks.push_back(chunk);
    return accept;
  }
  std::vector<proto::TrajectoryChunk> chunks;
  bool accept = true;
};

using FakeWeights = testing::QueuedWeights;  // tests/util/fake_weights.h

proto::WeightsSnapshot Weights(uint64_t version, int obs_dim) { return testing::ConstantPolicyWeights(version, obs_dim); }

ActorOptions Options() {
  ActorOptions o;
  o.run_id = "r1";
  o.actor_id = "a1";
  o.task = proto::NAVIGATION;
  o.num_envs = 2;
  o.chunk_steps = 10;
  o.max_rounds_per_version = 0;  // Unpaced, unless a test paces it.
  return o;
}

TEST(ActorLoopTest, WaitsForAPolicyThenStreamsValidChunksWithTheVersionInUse) {
  FakeSink sink;
  FakeWeights weights;
  ActorLoop loop(Options(), &sink, &weights);
  EXPECT_FALSE(loop.RunRound());  // No weights yet: nothing stepped.
  EXPECT_TRUE(sink.chunks.empty());
  weights.queue.push_back(Weights(3, 14));
  ASSERT_TRUE(loop.RunRound());
  ASSERT_EQ(sink.chunks.size(), 2u);
  const auto spec = replay::ChunkSpecFor("r1", sim::MakeTask(proto::NAVIGATION)->spec());
  std::string detail;
  for (const auto& c : sink.chunks) {
    EXPECT_EQ(replay::CheckChunk(c, spec, &detail), "") << detail;
    EXPECT_EQ(c.policy_version(), 3u);
  }
  weights.queue.push_back(Weights(5, 14));
  ASSERT_TRUE(loop.RunRound());
  EXPECT_EQ(sink.chunks[2].policy_version(), 5u);
  EXPECT_EQ(sink.chunks[3].chunk_seq(), 3u);  // Sequence numbers continue across rounds.
  EXPECT_EQ(loop.stats().env_steps, 40u);
  EXPECT_EQ(loop.stats().policy_version, 5u);
}

// services.actor_lanes: 2 halves a round's wall time on two cores; the
// chunks are the ones one lane makes.
TEST(ActorLoopTest, TwoLanesStreamTheChunksOneLaneStreams) {
  proto::ExperimentConfig config;
  config.set_run_id("r1");
  config.set_task(proto::NAVIGATION);
  EXPECT_FALSE(ActorOptionsFromConfig(config).two_lanes);
  config.mutable_services()->set_actor_lanes(2);
  EXPECT_TRUE(ActorOptionsFromConfig(config).two_lanes);
  std::vector<std::vector<proto::TrajectoryChunk>> streams;
  for (bool two : {false, true}) {
    FakeSink sink;
    FakeWeights weights;
    ActorOptions options = Options();
    options.num_envs = 4;
    options.two_lanes = two;
    ActorLoop loop(options, &sink, &weights);
    weights.queue.push_back(Weights(1, 14));
    ASSERT_TRUE(loop.RunRound());
    ASSERT_TRUE(loop.RunRound());
    streams.push_back(sink.chunks);
  }
  ASSERT_EQ(streams[0].size(), 8u);
  ASSERT_EQ(streams[1].size(), streams[0].size());
  for (size_t i = 0; i < streams[0].size(); ++i) {
    EXPECT_EQ(streams[0][i].SerializeAsString(), streams[1][i].SerializeAsString()) << "chunk " << i;
  }
}

TEST(ActorLoopTest, WaitsForNewerWeightsAfterItsRoundsPerVersion) {
  FakeSink sink;
  FakeWeights weights;
  ActorOptions options = Options();
  options.max_rounds_per_version = 2;
  options.stalled_round_period_s = 60;  // Do not step on while the test runs.
  ActorLoop loop(options, &sink, &weights);
  weights.queue.push_back(Weights(1, 14));
  EXPECT_TRUE(loop.RunRound());
  EXPECT_TRUE(loop.RunRound());
  EXPECT_FALSE(loop.RunRound());  // Two rounds on version 1: wait.
  EXPECT_EQ(sink.chunks.size(), 4u);
  weights.queue.push_back(Weights(2, 14));
  EXPECT_TRUE(loop.RunRound());
  EXPECT_EQ(sink.chunks.back().policy_version(), 2u);
}

// A clock that moves only when the test says.
struct ManualClock {
  std::chrono::steady_clock::time_point t{std::chrono::hours(1)};
  std::function<std::chrono::steady_clock::time_point()> Now() {
    return [this] { return t; };
  }
  void Advance(std::chrono::milliseconds d) { t += d; }
};

TEST(ActorLoopTest, KeepsSteppingSlowlyWhileNoNewerWeightsCome) {
  FakeSink sink;
  FakeWeights weights;
  ManualClock clock;
  ActorOptions options = Options();
  options.max_rounds_per_version = 1;
  options.stalled_round_period_s = 0.05;
  options.now = clock.Now();
  ActorLoop loop(options, &sink, &weights);
  weights.queue.push_back(Weights(1, 14));
  EXPECT_TRUE(loop.RunRound());
  clock.Advance(std::chrono::milliseconds(49));
  EXPECT_FALSE(loop.RunRound()) << "within the period: wait for newer weights";
  clock.Advance(std::chrono::milliseconds(1));
  EXPECT_TRUE(loop.RunRound());  // The learner is away: one more round after the period.
  EXPECT_FALSE(loop.RunRound());
}

class FakeCredit : public CreditLink {
 public:
  std::optional<uint64_t> RoundsAllowed() override { return allowed; }
  std::optional<uint64_t> LearnerVersion() override { return learner_version; }
  void Report(uint64_t rounds_done, uint32_t round_steps) override { reports.push_back({rounds_done, round_steps}); }
  std::optional<uint64_t> allowed;
  std::optional<uint64_t> learner_version;
  std::vector<std::pair<uint64_t, uint32_t>> reports;
};

TEST(ActorLoopTest, StepsOnlyTheRoundsTheReplaysCreditAllowsAndReportsWhereItIs) {
  FakeSink sink;
  FakeWeights weights;
  FakeCredit credit;
  ManualClock clock;
  ActorOptions options = Options();
  options.max_rounds_per_version = 1;  // Ignored under credit: the replay paces.
  options.incarnation = 77;
  options.now = clock.Now();
  ActorLoop loop(options, &sink, &weights, &credit);
  weights.queue.push_back(Weights(1, 14));
  EXPECT_FALSE(loop.RunRound()) << "no grant yet";
  ASSERT_EQ(credit.reports.size(), 1u);
  EXPECT_EQ(credit.reports[0], std::make_pair(uint64_t{0}, uint32_t{20})) << "2 envs × 10 steps a round";
  EXPECT_TRUE(sink.chunks.empty());
  credit.allowed = 2;
  EXPECT_TRUE(loop.RunRound());
  EXPECT_TRUE(loop.RunRound()) << "a second round on the same version: the credit allows it";
  EXPECT_FALSE(loop.RunRound()) << "credit used up";
  EXPECT_EQ(sink.chunks.size(), 4u);
  for (const auto& c : sink.chunks) EXPECT_EQ(c.actor_incarnation(), 77u) << "the credit's incarnation, on every chunk";
  EXPECT_EQ(loop.stats().rounds, 2u);
  EXPECT_EQ(credit.reports[1].first, 1u);  // After each round, at once.
  EXPECT_EQ(credit.reports[2].first, 2u);
  clock.Advance(std::chrono::milliseconds(30));
  credit.allowed = 3;
  EXPECT_TRUE(loop.RunRound());
  EXPECT_DOUBLE_EQ(loop.stats().wait_credit_seconds, 0.03) << "the idle time counts as waiting for credit";
  EXPECT_EQ(loop.stats().env_steps, 60u);
  // Still waiting, it re-reports every 250 ms (a restarted replay learns of it; write-offs need it).
  const size_t reported = credit.reports.size();
  EXPECT_FALSE(loop.RunRound());
  clock.Advance(std::chrono::milliseconds(100));
  EXPECT_FALSE(loop.RunRound());
  EXPECT_EQ(credit.reports.size(), reported) << "not before 250 ms";
  clock.Advance(std::chrono::milliseconds(160));
  EXPECT_FALSE(loop.RunRound());
  ASSERT_EQ(credit.reports.size(), reported + 1);
  EXPECT_EQ(credit.reports.back().first, 3u);
}

// Its newer weights never came (refused, lost): stepping on, it would make
// steps the replay drops as stale, so it waits for weights though granted.
TEST(ActorLoopTest, AnActorWhoseWeightsAreTooOldForTheLearnerWaitsForNewerOnes) {
  FakeSink sink;
  FakeWeights weights;
  FakeCredit credit;
  ManualClock clock;
  ActorOptions options = Options();
  options.max_policy_lag = 4;
  options.now = clock.Now();
  ActorLoop loop(options, &sink, &weights, &credit);
  weights.queue.push_back(Weights(1, 14));
  credit.allowed = 10;
  credit.learner_version = 5;
  EXPECT_TRUE(loop.RunRound()) << "version 1 is 4 behind: still trained on";
  credit.learner_version = 6;
  const size_t reported = credit.reports.size();
  EXPECT_FALSE(loop.RunRound());
  clock.Advance(std::chrono::milliseconds(300));
  EXPECT_FALSE(loop.RunRound());
  EXPECT_EQ(credit.reports.size(), reported) << "quiet: the replay gives its rounds to actors that can use them";
  clock.Advance(std::chrono::milliseconds(40));
  weights.queue.push_back(Weights(6, 14));
  EXPECT_TRUE(loop.RunRound());
  EXPECT_DOUBLE_EQ(loop.stats().wait_weights_seconds, 0.34) << "counted as waiting for weights, not credit";
  EXPECT_DOUBLE_EQ(loop.stats().wait_credit_seconds, 0.0);
  EXPECT_EQ(loop.stats().rounds, 2u);
}

TEST(ActorLoopTest, OffPolicyActorsAreNotPacedByCredit) {
  FakeSink sink;
  FakeWeights weights;
  FakeCredit credit;
  ActorOptions options = Options();
  options.whole_episodes = true;
  options.incarnation = 78;
  ActorLoop loop(options, &sink, &weights, &credit);
  weights.queue.push_back(Weights(1, 14));
  EXPECT_TRUE(loop.RunRound()) << "the off-policy table's rate limiter paces these";
  EXPECT_TRUE(credit.reports.empty());
  ASSERT_FALSE(sink.chunks.empty());
  EXPECT_EQ(sink.chunks[0].actor_incarnation(), 78u);
}

TEST(ActorLoopTest, BadWeightsAreIgnoredAndTheOldPolicyKeepsRunning) {
  FakeSink sink;
  FakeWeights weights;
  ActorLoop loop(Options(), &sink, &weights);
  weights.queue.push_back(Weights(1, 14));
  ASSERT_TRUE(loop.RunRound());
  weights.queue.push_back(Weights(2, 16));  // Another task's observation size.
  ASSERT_TRUE(loop.RunRound());
  EXPECT_EQ(loop.stats().policy_version, 1u);
  EXPECT_EQ(loop.stats().weights_rejected, 1u);
  proto::WeightsSnapshot nan = Weights(3, 14);
  nan.mutable_tensors(0)->set_data(0, std::nanf(""));  // Would act NaN, which the environment refuses.
  weights.queue.push_back(nan);
  ASSERT_TRUE(loop.RunRound());
  EXPECT_EQ(loop.stats().policy_version, 1u);
  EXPECT_EQ(loop.stats().weights_rejected, 2u);
  sink.accept = false;  // The stream refuses: counted, the actor goes on.
  const size_t tried = sink.chunks.size();
  ASSERT_TRUE(loop.RunRound());
  EXPECT_EQ(loop.stats().chunks_failed, 2u);
  EXPECT_EQ(sink.chunks.size(), tried + 1) << "the round's other chunk is not tried: each refusal blocked 10 s";
  sink.accept = true;
  ASSERT_TRUE(loop.RunRound());
  EXPECT_EQ(sink.chunks.size(), tried + 3) << "the next round tries again";
  EXPECT_EQ(loop.stats().chunks_failed, 2u);
}

proto::WeightsSnapshot Stamped(uint64_t version, uint64_t epoch, int64_t started_ms) {
  proto::WeightsSnapshot w;
  w.set_version(version);
  w.set_learner_epoch(epoch);
  w.set_epoch_started_unix_ms(started_ms);
  return w;
}

// A gate whose wall clock reads *now_ms.
rollout::WeightsGate GateAt(const int64_t* now_ms, uint64_t max_version_jump = 100000) {
  rollout::WeightsGateOptions o;
  o.max_version_jump = max_version_jump;
  o.now_unix_ms = [now_ms] { return *now_ms; };
  return rollout::WeightsGate(o);
}

TEST(WeightsGateTest, FollowsOneEpochAndRefusesJumpsAndOlderEpochs) {
  const int64_t now = 1000;
  rollout::WeightsGate gate = GateAt(&now, 1000);
  std::string reason, detail;
  EXPECT_EQ(gate.Check(Stamped(50, 7, 100), &reason, &detail), rollout::WeightsGate::Verdict::kAdopt) << "the first is taken";
  gate.Adopt(Stamped(50, 7, 100));
  EXPECT_EQ(gate.Check(Stamped(50, 7, 100), &reason, &detail), rollout::WeightsGate::Verdict::kNotNewer);
  EXPECT_EQ(gate.Check(Stamped(51, 7, 100), &reason, &detail), rollout::WeightsGate::Verdict::kAdopt);
  // The forged copy: the learner's own epoch, a version far ahead.
  EXPECT_EQ(gate.Check(Stamped(999999, 7, 100), &reason, &detail), rollout::WeightsGate::Verdict::kRefuse);
  EXPECT_EQ(reason, rollout::weights_refusal::kVersionJump);
  EXPECT_NE(detail.find("999999"), std::string::npos) << detail;
  // A restarted learner: a later epoch, resumed below the version in use.
  EXPECT_EQ(gate.Check(Stamped(40, 9, 200), &reason, &detail), rollout::WeightsGate::Verdict::kAdopt);
  // An epoch that began no later than the one in use.
  EXPECT_EQ(gate.Check(Stamped(60, 3, 100), &reason, &detail), rollout::WeightsGate::Verdict::kRefuse);
  EXPECT_EQ(reason, rollout::weights_refusal::kOldEpoch);
}

// The plain bus's two forgeries (issue 31): a copy of the learner's newest
// weights under a new epoch that "began" an hour from now, and one that began
// just after the learner's (within the skew bound, so believed) and then goes
// quiet while the learner keeps publishing.
TEST(WeightsGateTest, AFutureEpochIsRefusedAndASilentOneYieldsToTheLearnerThatIsAlive) {
  const int64_t t0 = 1'797'000'000'000;  // The learner's epoch began here.
  int64_t now = t0 + 600'000;
  rollout::WeightsGate gate = GateAt(&now);
  std::string reason, detail;
  using V = rollout::WeightsGate::Verdict;
  ASSERT_EQ(gate.Check(Stamped(2703, 7, t0), &reason, &detail), V::kAdopt);
  gate.Adopt(Stamped(2703, 7, t0));
  for (int copy = 0; copy < 3; ++copy) {  // Published three times, an hour ahead.
    EXPECT_EQ(gate.Check(Stamped(7, 99, now + 3'600'000), &reason, &detail), V::kRefuse);
    EXPECT_EQ(reason, rollout::weights_refusal::kFutureEpoch);
  }
  EXPECT_NE(detail.find("3600 s from now"), std::string::npos) << detail;
  EXPECT_EQ(gate.Check(Stamped(2704, 7, t0), &reason, &detail), V::kAdopt) << "the learner keeps its actors";
  gate.Adopt(Stamped(2704, 7, t0));
  // Not even a fresh actor takes the first snapshot from the future.
  int64_t fresh_now = now;
  rollout::WeightsGate fresh = GateAt(&fresh_now);
  EXPECT_EQ(fresh.Check(Stamped(7, 99, now + 3'600'000), &reason, &detail), V::kRefuse);

  // Within the bound: believed (a restarted learner looks the same).
  const int64_t forged_start = now + 10'000;
  ASSERT_EQ(gate.Check(Stamped(7, 98, forged_start), &reason, &detail), V::kAdopt);
  gate.Adopt(Stamped(7, 98, forged_start));
  now += 1'000;
  EXPECT_EQ(gate.Check(Stamped(2705, 7, t0), &reason, &detail), V::kRefuse);
  EXPECT_EQ(reason, rollout::weights_refusal::kOldEpoch) << "while the stranger is heard";
  now += 31'000;  // The stranger has said nothing for 31 s; the learner publishes on.
  ASSERT_EQ(gate.Check(Stamped(2706, 7, t0), &reason, &detail), V::kAdopt) << detail;
  gate.Adopt(Stamped(2706, 7, t0));
  // Replaying the stranger's packets does not capture the actor again.
  EXPECT_EQ(gate.Check(Stamped(7, 98, forged_start), &reason, &detail), V::kRefuse);
  EXPECT_EQ(reason, rollout::weights_refusal::kSilentEpoch);
  EXPECT_EQ(gate.Check(Stamped(2707, 7, t0), &reason, &detail), V::kAdopt);

  // epoch_silence_s 0: the epoch followed never yields to an earlier one.
  rollout::WeightsGateOptions never;
  never.epoch_silence_ms = 0;
  never.now_unix_ms = [&now] { return now; };
  rollout::WeightsGate patient(never);
  patient.Adopt(Stamped(7, 98, forged_start));
  now += 3'600'000;
  EXPECT_EQ(patient.Check(Stamped(2708, 7, t0), &reason, &detail), V::kRefuse);
}

TEST(ActorLoopTest, AForgedVersionIsRefusedAndTheLearnersNextVersionIsTaken) {
  ActorOptions options = Options();
  std::vector<std::string> refusals;
  options.on_weights_refused = [&](const std::string& reason, const std::string&) { refusals.push_back(reason); };
  FakeSink sink;
  FakeWeights weights;
  ActorLoop loop(options, &sink, &weights);
  auto stamped = [](uint64_t version) {
    proto::WeightsSnapshot w = Weights(version, 14);
    w.set_learner_epoch(7);
    w.set_epoch_started_unix_ms(100);
    return w;
  };
  weights.queue.push_back(stamped(1));
  ASSERT_TRUE(loop.RunRound());
  weights.queue.push_back(stamped(999999));  // The learner's snapshot, copied, with a forged version.
  loop.RunRound();
  EXPECT_EQ(loop.stats().policy_version, 1u);
  EXPECT_EQ(loop.stats().weights_refused, 1u);
  EXPECT_EQ(refusals, std::vector<std::string>{rollout::weights_refusal::kVersionJump});
  weights.queue.push_back(stamped(2));
  loop.RunRound();
  EXPECT_EQ(loop.stats().policy_version, 2u) << "the learner's next version is still newer";
  EXPECT_EQ(loop.stats().newest_version_seen, 2u) << "the forged version does not count as seen (policy lag)";
}

TEST(PolicyEvalTest, RunsWholeEpisodesReproducibly) {
  const nn::EigenPolicy policy = nn::EigenPolicy::FromSnapshot(Weights(1, 14));
  rollout::EvalOptions options;
  options.episodes = 3;
  options.deterministic = false;
  const rollout::EvalResult a = rollout::EvaluatePolicy(policy, proto::NAVIGATION, {}, options);
  const rollout::EvalResult b = rollout::EvaluatePolicy(policy, proto::NAVIGATION, {}, options);
  EXPECT_EQ(a.episodes, 3);
  EXPECT_EQ(a.steps, 3 * sim::MakeEnv(proto::NAVIGATION, {})->episode_length());
  EXPECT_EQ(a.mean_return, b.mean_return) << "same seed, same episodes";
  EXPECT_GT(a.std_return, 0);
  options.seed = 2;
  EXPECT_NE(rollout::EvaluatePolicy(policy, proto::NAVIGATION, {}, options).mean_return, a.mean_return);
  EXPECT_FALSE(a.defines_risky);
  EXPECT_EQ(a.risky_state_rate, 0);
}

// Robots that stand still keep their start spacing: every step is risky, or none is.
TEST(PolicyEvalTest, RiskyStateRateCountsRobotsCloserThanTheRiskyGap) {
  const auto env = sim::MakeEnv(proto::FORMATION_CHANGE, {});
  const sim::TaskSpec& spec = env->spec();
  ASSERT_GT(spec.risky_gap, 0);
  const nn::EigenPolicy still =
      nn::EigenPolicy::FromSnapshot(testing::ConstantPolicyWeights(1, spec.obs_dim, spec.action.dim, false, 0.f));
  rollout::EvalOptions options;
  options.episodes = 1;
  options.seed = 3;
  const rollout::EvalResult r = rollout::EvaluatePolicy(still, proto::FORMATION_CHANGE, {}, options);
  env->Reset(options.seed);
  double closest = 1e9;
  for (int i = 0; i < spec.num_robots; ++i)
    for (int j = i + 1; j < spec.num_robots; ++j)
      closest = std::min(closest, (env->world().Position2(i) - env->world().Position2(j)).norm() - 2 * spec.robot_radius);
  EXPECT_TRUE(r.defines_risky);
  EXPECT_EQ(r.risky_state_rate, closest < spec.risky_gap ? 1.0 : 0.0) << "closest gap at the start " << closest;
  EXPECT_EQ(r.success_rate, 0) << "standing robots do not reach their goals";
}

TEST(PolicyEvalTest, WeightsOfAnotherTaskAreAClearError) {
  const nn::EigenPolicy navigation = nn::EigenPolicy::FromSnapshot(Weights(1, 14));
  try {
    rollout::EvaluatePolicy(navigation, proto::FORMATION_CHANGE, {}, {});
    FAIL() << "evaluated navigation weights on formation change";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("observations of size 14"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pse::actor
