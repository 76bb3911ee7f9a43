// The actor loop with in-memory fakes for the weights topic and the chunk stream.
#include <gtest/gtest.h>

#include <deque>
#include <thread>

#include "actor/actor_loop.h"
#include "nn/model_spec.h"
#include "replay/chunk_check.h"
#include "sim/make_env.h"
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

class FakeWeights : public WeightsSource {
 public:
  std::optional<proto::WeightsSnapshot> Poll() override {
    if (queue.empty()) return std::nullopt;
    auto s = queue.front();
    queue.pop_front();
    return s;
  }
  std::deque<proto::WeightsSnapshot> queue;
};

// Zero weights make a uniform policy; only the shapes matter here.
proto::WeightsSnapshot Weights(uint64_t version, int obs_dim) {
  const proto::ModelSpec spec = nn::MlpSpec(obs_dim, 18, 5, true, {8}, false);
  proto::WeightsSnapshot s;
  *s.mutable_spec() = spec;
  s.set_version(version);
  auto add = [&](const std::string& name, std::vector<int64_t> shape) {
    auto* t = s.add_tensors();
    t->set_name(name);
    int64_t n = 1;
    for (int64_t d : shape) {
      t->add_shape(d);
      n *= d;
    }
    for (int64_t i = 0; i < n; ++i) t->add_data(name.find("ln0.weight") != std::string::npos ? 1.f : 0.f);
  };
  add("actor.fc0.weight", {8, obs_dim});
  add("actor.fc0.bias", {8});
  add("actor.ln0.weight", {8});
  add("actor.ln0.bias", {8});
  add("actor.head.weight", {5, 8});
  add("actor.head.bias", {5});
  return s;
}

ActorOptions Options() {
  ActorOptions o;
  o.run_id = "r1";
  o.actor_id = "a1";
  o.task = proto::NAVIGATION;
  o.num_envs = 2;
  o.chunk_steps = 10;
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

TEST(ActorLoopTest, KeepsSteppingSlowlyWhileNoNewerWeightsCome) {
  FakeSink sink;
  FakeWeights weights;
  ActorOptions options = Options();
  options.max_rounds_per_version = 1;
  options.stalled_round_period_s = 0.05;
  ActorLoop loop(options, &sink, &weights);
  weights.queue.push_back(Weights(1, 14));
  EXPECT_TRUE(loop.RunRound());
  EXPECT_FALSE(loop.RunRound());
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  EXPECT_TRUE(loop.RunRound());  // The learner is away: one more round after the period.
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
  sink.accept = false;  // The stream refuses: counted, the actor goes on.
  ASSERT_TRUE(loop.RunRound());
  EXPECT_EQ(loop.stats().chunks_failed, 2u);
}

}  // namespace
}  // namespace pse::actor
