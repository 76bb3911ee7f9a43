// Replay-side pieces: chunk validation, the on-policy FIFO, chunk <-> batch.
#include <gtest/gtest.h>

#include <map>
#include <thread>

#include "core/error.h"
#include "rollout/chunks.h"
#include "replay/chunk_check.h"
#include "replay/offpolicy_table.h"
#include "rollout/episodes.h"
#include "replay/onpolicy_buffer.h"
#include "replay/pending_requests.h"
#include "sim/make_env.h"

namespace pse {
namespace {

rollout::RolloutBatch SmallBatch(int envs, int steps) {
  std::mt19937_64 rng(3);
  // Random actions through a real environment, packed as a batch.
  rollout::RolloutBatch b;
  auto env = sim::MakeEnv(proto::NAVIGATION, sim::EnvOptions{});
  const auto& spec = env->spec();
  b.steps = steps;
  b.envs = envs;
  b.agents = spec.num_agents;
  b.obs.resize(steps * envs * spec.num_agents, spec.obs_dim);
  b.actions.resize(steps * envs * spec.num_agents, 1);
  b.states.resize(steps * envs, spec.state_dim);
  b.log_probs = Eigen::VectorXf::Constant(steps * envs * spec.num_agents, -1.6f);
  b.rewards.resize(steps * envs * spec.num_agents);
  b.dones.resize(steps * envs);
  b.next_states.resize(envs, spec.state_dim);
  for (int t = 0; t < steps; ++t)
    for (int e = 0; e < envs; ++e) {
      const int row = t * envs + e;
      b.obs.middleRows(row * spec.num_agents, spec.num_agents) = env->Observations();
      b.states.row(row) = env->State().transpose();
      const Eigen::MatrixXf a = env->RandomActions(rng);
      b.actions.middleRows(row * spec.num_agents, spec.num_agents) = a;
      const auto r = env->Step(a);
      b.rewards.segment(row * spec.num_agents, spec.num_agents) = r.rewards;
      b.dones(row) = r.done ? 1.f : 0.f;
    }
  for (int e = 0; e < envs; ++e) b.next_states.row(e) = env->State().transpose();
  return b;
}

rollout::ChunkOrigin Origin() {
  rollout::ChunkOrigin o;
  o.run_id = "r1";
  o.actor_id = "actor-1";
  o.policy_version = 7;
  o.task = proto::NAVIGATION;
  return o;
}

TEST(ChunksTest, BatchToChunksAndBackIsExact) {
  const rollout::RolloutBatch b = SmallBatch(3, 6);
  const auto chunks = rollout::ChunksFromBatch(b, Origin());
  ASSERT_EQ(chunks.size(), 3u);
  EXPECT_EQ(chunks[2].chunk_seq(), 2u);
  EXPECT_EQ(chunks[1].num_steps(), 6u);
  const rollout::RolloutBatch back = rollout::BatchFromChunks(chunks);
  EXPECT_EQ(back.obs, b.obs);
  EXPECT_EQ(back.states, b.states);
  EXPECT_EQ(back.actions, b.actions);
  EXPECT_EQ(back.rewards, b.rewards);
  EXPECT_EQ(back.dones, b.dones);
  EXPECT_EQ(back.next_states, b.next_states);
  auto uneven = chunks;
  uneven[1].mutable_rewards()->RemoveLast();
  EXPECT_THROW(rollout::BatchFromChunks(uneven), Error);
}

TEST(ChunkCheckTest, AcceptsGoodChunksAndNamesWhatIsWrongWithBadOnes) {
  const auto spec = replay::ChunkSpecFor("r1", sim::MakeTask(proto::NAVIGATION)->spec());
  const auto good = rollout::ChunksFromBatch(SmallBatch(1, 4), Origin()).front();
  std::string detail;
  EXPECT_EQ(replay::CheckChunk(good, spec, &detail), "");
  auto foreign = good;
  foreign.set_run_id("r2");
  EXPECT_EQ(replay::CheckChunk(foreign, spec, &detail), replay::reject::kForeignRun);
  auto task = good;
  task.set_task(proto::PREDATOR_PREY);
  EXPECT_EQ(replay::CheckChunk(task, spec, &detail), replay::reject::kUnknownTask);
  auto shape = good;
  shape.mutable_observations()->RemoveLast();
  EXPECT_EQ(replay::CheckChunk(shape, spec, &detail), replay::reject::kBadShape);
  EXPECT_NE(detail.find("obs 14"), std::string::npos) << detail;
  auto nan = good;
  nan.set_rewards(2, std::nanf(""));
  EXPECT_EQ(replay::CheckChunk(nan, spec, &detail), replay::reject::kNonFinite);
  auto action = good;
  action.set_actions(0, 7);
  EXPECT_EQ(replay::CheckChunk(action, spec, &detail), replay::reject::kBadAction);
}

TEST(ChunkCheckTest, WholeEpisodesNeedNoLogProbsButOnPolicyChunksDo) {
  const sim::TaskSpec task = sim::MakeTask(proto::NAVIGATION)->spec();
  rollout::EpisodeCollector collector(proto::NAVIGATION, {}, 1, 3);
  std::mt19937_64 rng(1);
  rollout::EpisodeStats stats;
  proto::TrajectoryChunk episode = collector.Collect(nullptr, rollout::Exploration::Uniform(), rng, &stats).front();
  episode.set_run_id("r1");
  std::string detail;
  EXPECT_EQ(replay::CheckChunk(episode, replay::ChunkSpecFor("r1", task, /*whole_episodes=*/true), &detail), "") << detail;
  EXPECT_EQ(replay::CheckChunk(episode, replay::ChunkSpecFor("r1", task), &detail), replay::reject::kBadShape);
  episode.set_next_observations(0, std::nanf(""));
  EXPECT_EQ(replay::CheckChunk(episode, replay::ChunkSpecFor("r1", task, true), &detail), replay::reject::kNonFinite);
}

proto::TrajectoryChunk Chunk(uint64_t version, uint32_t steps, uint64_t seq) {
  proto::TrajectoryChunk c;
  c.set_policy_version(version);
  c.set_num_steps(steps);
  c.set_chunk_seq(seq);
  return c;
}

TEST(OnPolicyBufferTest, ServesOldestFreshChunksAndDropsStaleOnes) {
  replay::OnPolicyBuffer buffer(/*max_policy_lag=*/2);
  EXPECT_TRUE(buffer.Insert(Chunk(5, 10, 0), 5));
  EXPECT_TRUE(buffer.Insert(Chunk(5, 10, 1), 5));
  EXPECT_FALSE(buffer.Insert(Chunk(1, 10, 2), 5));  // 4 versions behind: stale on arrival.
  EXPECT_TRUE(buffer.Insert(Chunk(6, 10, 3), 6));
  auto batch = buffer.TakeBatch(15, 6, std::chrono::milliseconds(100));
  ASSERT_TRUE(batch.has_value());
  ASSERT_EQ(batch->size(), 2u);  // 20 ≥ 15 steps, oldest first.
  EXPECT_EQ((*batch)[0].chunk_seq(), 0u);
  EXPECT_EQ((*batch)[1].chunk_seq(), 1u);
  // The learner moved to version 9: the version-6 chunk is now stale.
  EXPECT_FALSE(buffer.TakeBatch(5, 9, std::chrono::milliseconds(50)).has_value());
  const auto stats = buffer.stats();
  EXPECT_EQ(stats.inserted, 3u);
  EXPECT_EQ(stats.dropped_stale, 2u);
  EXPECT_EQ(stats.served_chunks, 2u);
  EXPECT_EQ(stats.size_chunks, 0u);
  // The same in env steps, counted by where they went.
  EXPECT_EQ(stats.inserted_steps, 30u);
  EXPECT_EQ(stats.dropped_stale_steps, 20u);
  EXPECT_EQ(stats.served_steps, 20u);
}

TEST(OnPolicyBufferTest, AllFreshTakesEveryFreshChunkOnceThereAreEnough) {
  replay::OnPolicyBuffer buffer(/*max_policy_lag=*/1);
  EXPECT_TRUE(buffer.Insert(Chunk(3, 10, 0), 3));
  EXPECT_FALSE(buffer.TakeBatch(15, 3, std::chrono::milliseconds(0), /*all_fresh=*/true).has_value()) << "10 < 15";
  for (uint64_t seq = 1; seq < 4; ++seq) EXPECT_TRUE(buffer.Insert(Chunk(3, 10, seq), 3));
  auto batch = buffer.TakeBatch(15, 3, std::chrono::milliseconds(0), /*all_fresh=*/true);
  ASSERT_TRUE(batch.has_value());
  EXPECT_EQ(batch->size(), 4u) << "all of them, not just the oldest 20 steps";
  EXPECT_EQ(buffer.stats().served_steps, 40u);
  EXPECT_EQ(buffer.stats().size_steps, 0u);
  // Stale ones are never part of it.
  EXPECT_TRUE(buffer.Insert(Chunk(3, 10, 4), 3));
  EXPECT_TRUE(buffer.Insert(Chunk(5, 10, 5), 5));
  EXPECT_TRUE(buffer.Insert(Chunk(5, 10, 6), 5));
  batch = buffer.TakeBatch(15, 5, std::chrono::milliseconds(0), /*all_fresh=*/true);
  ASSERT_TRUE(batch.has_value());
  ASSERT_EQ(batch->size(), 2u);
  EXPECT_EQ((*batch)[0].chunk_seq(), 5u);
  EXPECT_EQ(buffer.stats().dropped_stale_steps, 10u);
}

TEST(OnPolicyBufferTest, ByteBoundPushesOutTheOldestAndCountsThem) {
  const uint64_t one = Chunk(5, 10, 0).ByteSizeLong();
  replay::OnPolicyBuffer buffer(/*max_policy_lag=*/4, /*max_bytes=*/3 * one + one / 2);
  for (uint64_t seq = 0; seq < 5; ++seq) EXPECT_TRUE(buffer.Insert(Chunk(5, 10, seq), 5));
  auto stats = buffer.stats();
  EXPECT_EQ(stats.size_chunks, 3u);
  EXPECT_LE(stats.size_bytes, 3 * one + one / 2);
  EXPECT_EQ(stats.size_bytes, 3 * one);
  EXPECT_EQ(stats.dropped_full, 2u);
  auto batch = buffer.TakeBatch(30, 5, std::chrono::milliseconds(100));
  ASSERT_TRUE(batch.has_value());
  ASSERT_EQ(batch->size(), 3u);
  EXPECT_EQ((*batch)[0].chunk_seq(), 2u) << "the two oldest went";
  EXPECT_EQ(buffer.stats().size_bytes, 0u);
  // A chunk larger than the whole bound is refused, counted, and pushes out nothing.
  EXPECT_TRUE(buffer.Insert(Chunk(5, 10, 9), 5));
  replay::OnPolicyBuffer tiny(4, one / 2);
  EXPECT_FALSE(tiny.Insert(Chunk(5, 10, 0), 5));
  EXPECT_EQ(tiny.stats().dropped_full, 1u);
  // The ledger balances: inserted = served + dropped_full (+ stale) + stored.
  stats = buffer.stats();
  EXPECT_EQ(stats.inserted, stats.served_chunks + stats.dropped_full + stats.size_chunks);
}

TEST(OnPolicyBufferTest, TakeWaitsForDataAndCloseWakesIt) {
  replay::OnPolicyBuffer buffer(4);
  std::thread producer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    buffer.Insert(Chunk(1, 25, 0), 1);
  });
  auto batch = buffer.TakeBatch(20, 1, std::chrono::milliseconds(5000));
  producer.join();
  ASSERT_TRUE(batch.has_value());
  EXPECT_EQ(batch->size(), 1u);
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    buffer.Close();
  });
  EXPECT_FALSE(buffer.TakeBatch(20, 1, std::chrono::milliseconds(5000)).has_value());
  closer.join();
}

}  // namespace
}  // namespace pse

namespace pse::replay {
namespace {

proto::TrajectoryChunk Seq(uint64_t seq) {
  proto::TrajectoryChunk c;
  c.set_chunk_seq(seq);
  c.set_num_steps(10);
  return c;
}

TEST(ChunkCheckTest, AChunkAheadOfTheLearnersVersionIsAnomalous) {
  std::string detail;
  EXPECT_FALSE(VersionAhead(999999, std::nullopt, &detail)) << "no request yet: nothing to compare with";
  EXPECT_FALSE(VersionAhead(41, 40, &detail)) << "one version of slack";
  EXPECT_TRUE(VersionAhead(999999, 40, &detail));
  EXPECT_NE(detail.find("999999"), std::string::npos) << detail;
}

proto::SampleRequest WaitingRequest(const std::string& learner, uint64_t id = 0) {
  proto::SampleRequest r;
  r.set_learner_id(learner);
  r.set_request_id(id);
  return r;
}

TEST(PendingRequestsTest, OneRequestPerLearnerServedInTheOrderTheyFirstAsked) {
  PendingRequests pending;
  const auto t = PendingRequests::Clock::now();
  pending.Add(WaitingRequest("rank-1", 1), t);
  pending.Add(WaitingRequest("rank-0", 1), t);
  pending.Add(WaitingRequest("rank-1", 2), t);  // A newer request replaces the older, in its place.
  ASSERT_EQ(pending.size(), 2u);
  EXPECT_EQ(pending.front().learner_id(), "rank-1");
  EXPECT_EQ(pending.front().request_id(), 2u);
  pending.PopFront(t);
  EXPECT_EQ(pending.front().learner_id(), "rank-0");
  pending.PopFront(t);
  EXPECT_TRUE(pending.empty());
}

TEST(PendingRequestsTest, ARequestNotReSentForTheSilenceIsDroppedAndAReSentOneKept) {
  PendingRequests pending(std::chrono::seconds(3));
  const auto t = PendingRequests::Clock::now();
  pending.Add(WaitingRequest("dead"), t);
  pending.Add(WaitingRequest("alive"), t);
  pending.Add(WaitingRequest("late"), t + std::chrono::seconds(2));
  pending.DropSilent(t + std::chrono::seconds(3));
  EXPECT_EQ(pending.size(), 3u) << "silent for exactly the limit: kept";
  pending.Add(WaitingRequest("alive"), t + std::chrono::seconds(3));  // Re-sent: its place stays, its clock restarts.
  pending.DropSilent(t + std::chrono::seconds(4));
  EXPECT_EQ(pending.dropped_silent(), 1u);
  ASSERT_EQ(pending.size(), 2u);
  EXPECT_EQ(pending.front().learner_id(), "alive");
  EXPECT_EQ(pending.at(1).learner_id(), "late");
  pending.PopFront(t);
  pending.DropSilent(t + std::chrono::seconds(6));
  EXPECT_EQ(pending.dropped_silent(), 2u) << "the clocks followed their requests through PopFront";
  EXPECT_TRUE(pending.empty());
}

TEST(PendingRequestsTest, ARequestReSentAfterItWasServedIsNotQueuedAgain) {
  PendingRequests pending;
  const auto t = PendingRequests::Clock::now();
  ASSERT_TRUE(pending.Add(WaitingRequest("rank-0", 4), t));
  pending.PopFront(t);  // Served; the learner timed out meanwhile and asks again under the same id.
  EXPECT_FALSE(pending.Add(WaitingRequest("rank-0", 4), t));
  EXPECT_FALSE(pending.Add(WaitingRequest("rank-0", 3), t)) << "older still";
  EXPECT_TRUE(pending.empty());
  EXPECT_EQ(pending.dropped_repeats(), 2u);
  EXPECT_TRUE(pending.Add(WaitingRequest("rank-0", 5), t)) << "its next request";
  EXPECT_TRUE(pending.Add(WaitingRequest("rank-1", 4), t)) << "another learner's ids are its own";
  EXPECT_TRUE(pending.Add(WaitingRequest("peer", 0), t));
  while (!pending.empty()) pending.PopFront(t);
  EXPECT_TRUE(pending.Add(WaitingRequest("peer", 0), t)) << "a request without an id is never a repeat";
}

// A batch lost on the bus: its learner keeps asking under the same id, and must
// be served again rather than wait for good; so must a learner restarted
// under the same id, whose ids count from 1 again.
TEST(PendingRequestsTest, AServedRequestStillAskedForAfterTheSilenceIsQueuedAgain) {
  PendingRequests pending(std::chrono::seconds(2));
  const auto t = PendingRequests::Clock::now();
  ASSERT_TRUE(pending.Add(WaitingRequest("rank-0", 4), t));
  pending.PopFront(t);
  EXPECT_FALSE(pending.Add(WaitingRequest("rank-0", 4), t + std::chrono::seconds(2))) << "within the silence: crossed";
  EXPECT_FALSE(pending.Add(WaitingRequest("rank-0", 3), t + std::chrono::seconds(2))) << "older, within the silence";
  ASSERT_TRUE(pending.Add(WaitingRequest("rank-0", 4), t + std::chrono::seconds(3))) << "still asking: lost";
  pending.PopFront(t + std::chrono::seconds(3));
  EXPECT_FALSE(pending.Add(WaitingRequest("rank-0", 4), t + std::chrono::seconds(4))) << "served again, then";
  pending.DropSilent(t + std::chrono::seconds(6));
  EXPECT_TRUE(pending.Add(WaitingRequest("rank-0", 1), t + std::chrono::seconds(6))) << "restarted under the same id";
  EXPECT_EQ(pending.dropped_repeats(), 3u);
  EXPECT_EQ(pending.dropped_silent(), 0u);
}

TEST(OffPolicyTableTest, EvictsOldestAndSamplesUniformly) {
  RateLimiterOptions limiter;
  limiter.samples_per_insert = 1000;  // Never limits sampling here.
  limiter.tolerance = 1e9;
  OffPolicyTable table(/*capacity=*/4, limiter, 1);
  for (uint64_t i = 0; i < 6; ++i) ASSERT_TRUE(table.Insert(Seq(i), std::chrono::milliseconds(10)));
  EXPECT_EQ(table.size(), 4u);  // 0 and 1 evicted.
  std::map<uint64_t, int> counts;
  auto batch = table.Sample(4000, std::chrono::milliseconds(10));
  ASSERT_TRUE(batch.has_value());
  for (const auto& c : *batch) ++counts[c.chunk_seq()];
  ASSERT_EQ(counts.size(), 4u);
  for (const auto& [seq, n] : counts) {
    EXPECT_GE(seq, 2u);
    EXPECT_NEAR(n, 1000, 150) << seq;
  }
}

TEST(OffPolicyTableTest, TheByteBoundEvictsTheOldestToo) {
  RateLimiterOptions limiter;
  limiter.tolerance = 1e9;
  proto::TrajectoryChunk big = Seq(0);
  for (int k = 0; k < 1000; ++k) big.add_states(1.f);  // ≈ 4 kB each.
  const size_t one = big.ByteSizeLong();
  OffPolicyTable table(/*capacity=*/100, limiter, 1, /*max_bytes=*/3 * one + one / 2);
  for (uint64_t i = 0; i < 5; ++i) {
    big.set_chunk_seq(i);
    ASSERT_TRUE(table.Insert(big, std::chrono::milliseconds(10)));
  }
  EXPECT_EQ(table.size(), 3u);
  EXPECT_EQ(table.evicted(), 2u);
  EXPECT_LE(table.bytes(), 3 * one + one / 2);
  auto batch = table.Sample(50, std::chrono::milliseconds(10));
  ASSERT_TRUE(batch.has_value());
  for (const auto& c : *batch) EXPECT_GE(c.chunk_seq(), 2u);  // Only the newest three are left.
}

TEST(OffPolicyTableTest, RateLimiterHoldsSamplesPerInsert) {
  RateLimiterOptions limiter;
  limiter.samples_per_insert = 2;
  limiter.tolerance = 4;
  limiter.min_size = 2;
  OffPolicyTable table(100, limiter, 1);
  EXPECT_TRUE(table.Insert(Seq(0), std::chrono::milliseconds(10)));
  EXPECT_FALSE(table.Sample(1, std::chrono::milliseconds(10)).has_value());  // Below min_size.
  EXPECT_TRUE(table.Insert(Seq(1), std::chrono::milliseconds(10)));
  // 2 inserts × 2 = 4 allowed, + tolerance 4 = 8 samples; the 9th must wait.
  EXPECT_TRUE(table.Sample(8, std::chrono::milliseconds(10)).has_value());
  EXPECT_FALSE(table.Sample(1, std::chrono::milliseconds(10)).has_value());
  EXPECT_TRUE(table.Insert(Seq(2), std::chrono::milliseconds(10)));  // Makes room for 2 more.
  EXPECT_TRUE(table.Sample(2, std::chrono::milliseconds(10)).has_value());
  // Inserting far ahead of sampling waits too: 3 inserts, 10 samples; excess after
  // one more insert needs 10 − 2·(inserts + 1) ≥ −4, so from 3 inserts at most 4 more.
  int accepted = 0;
  for (int i = 0; i < 10; ++i) accepted += table.Insert(Seq(10 + i), std::chrono::milliseconds(5)) ? 1 : 0;
  EXPECT_EQ(accepted, 4);
  std::thread sampler([&] { table.Sample(4, std::chrono::milliseconds(1000)); });
  EXPECT_TRUE(table.Insert(Seq(99), std::chrono::milliseconds(2000)));  // Unblocked by the sampler.
  sampler.join();
  table.Close();
  EXPECT_FALSE(table.Insert(Seq(100), std::chrono::milliseconds(1000)));
}

}  // namespace
}  // namespace pse::replay
