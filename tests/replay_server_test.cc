// The replay servers without DDS (Reverb's Table is tested without gRPC the
// same way): an inbox and an outbox in memory, a clock moved by hand, and
// real chunks from real environments.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <thread>
#include <utility>

#include "core/config/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/sealed_files.h"
#include "nn/eigen_policy.h"
#include "replay/offpolicy_server.h"
#include "replay/onpolicy_server.h"
#include "rollout/chunks.h"
#include "rollout/episodes.h"
#include "rollout/rollout.h"
#include "sim/make_env.h"
#include "sim/task_specs.h"
#include "tests/util/messages.h"

namespace pse::replay {
namespace {

using Clock = std::chrono::steady_clock;

class FakeInbox : public ReplayInbox {
 public:
  void PollChunks(size_t max, const std::function<void(const proto::TrajectoryChunk&)>& each) override {
    for (size_t n = 0; n < max && !chunks.empty(); ++n) {
      each(chunks.front());
      chunks.pop_front();
    }
  }
  std::vector<proto::SampleRequest> PollRequests() override { return std::exchange(requests, {}); }
  std::vector<proto::CreditRequest> PollCreditRequests() override { return std::exchange(credit, {}); }
  std::deque<proto::TrajectoryChunk> chunks;
  std::vector<proto::SampleRequest> requests;
  std::vector<proto::CreditRequest> credit;
};

class FakeOutbox : public ReplayOutbox {
 public:
  bool SendBatch(const proto::SampleBatch& b) override {
    if (while_sending) while_sending();
    if (accept) batches.push_back(b);
    return accept;
  }
  bool SendCredit(const proto::ActorCredit& c) override {
    credit.push_back(c);
    return true;
  }
  std::vector<proto::SampleBatch> batches;
  std::vector<proto::ActorCredit> credit;
  bool accept = true;
  std::function<void()> while_sending;  // E.g. the clock running on while a send blocks.
};

// Navigation, 2 envs × 5 steps per learner batch, lag 1.
proto::ExperimentConfig OnPolicyConfig() {
  proto::ExperimentConfig c = config::DefaultConfig();
  c.set_run_id("r1");
  c.set_task(proto::NAVIGATION);
  c.mutable_env()->set_num_envs(2);
  c.mutable_mappo()->set_rollout_steps(5);
  c.mutable_services()->set_max_policy_lag(1);
  c.mutable_services()->set_prefetch_batches(1);
  return c;
}

// One chunk per environment, acted by a uniform policy of `version`.
std::vector<proto::TrajectoryChunk> Chunks(int envs, int steps, uint64_t version, uint64_t seed,
                                           const std::string& actor = "actor-1") {
  rollout::RolloutCollector collector(proto::NAVIGATION, {}, envs, seed);
  const auto policy = nn::EigenPolicy::FromSnapshot(testing::ConstantPolicyWeights(version, collector.spec().obs_dim));
  std::mt19937_64 rng(seed);
  rollout::EpisodeStats stats;
  rollout::ChunkOrigin origin;
  origin.run_id = "r1";
  origin.actor_id = actor;
  origin.policy_version = version;
  origin.task = proto::NAVIGATION;
  origin.first_chunk_seq = seed * 100;
  return rollout::ChunksFromBatch(collector.Collect(policy, steps, rng, &stats), origin);
}

proto::SampleRequest Request(const std::string& learner, uint64_t id, uint32_t min_steps, uint64_t version) {
  proto::SampleRequest r;
  r.set_run_id("r1");
  r.set_learner_id(learner);
  r.set_request_id(id);
  r.set_min_steps(min_steps);
  r.set_learner_version(version);
  return r;
}

// An off-policy learner's request: `episodes` whole episodes.
proto::SampleRequest EpisodesRequest(const std::string& learner, uint64_t id, uint32_t episodes, uint64_t version) {
  proto::SampleRequest r = Request(learner, id, 0, version);
  r.set_episodes(episodes);
  return r;
}

struct OnPolicyFixture {
  explicit OnPolicyFixture(const proto::ExperimentConfig& c = OnPolicyConfig())
      : server(c, sim::MakeTaskSpec(c.task(), sim::EnvOptionsFromConfig(c)), &inbox, &outbox, [this] { return now; }) {}
  void Arrive(const std::vector<proto::TrajectoryChunk>& chunks) {
    for (const auto& c : chunks) inbox.chunks.push_back(c);
  }
  Clock::time_point now = Clock::time_point() + std::chrono::hours(1);
  FakeInbox inbox;
  FakeOutbox outbox;
  OnPolicyServer server;
};

TEST(OnPolicyServerTest, ServesAWaitingLearnerOnceEnoughFreshStepsArrived) {
  OnPolicyFixture f;
  f.inbox.requests.push_back(Request("learner-0", 1, 10, 3));
  f.server.RunOnce();
  EXPECT_TRUE(f.outbox.batches.empty());  // Nothing stored yet: the request waits.
  f.Arrive(Chunks(1, 5, 3, 1));
  f.server.RunOnce();
  EXPECT_TRUE(f.outbox.batches.empty());  // 5 of the 10 steps.
  f.Arrive(Chunks(1, 5, 3, 2));
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 1u);
  const proto::SampleBatch& b = f.outbox.batches[0];
  EXPECT_EQ(b.learner_id(), "learner-0");
  EXPECT_EQ(b.request_id(), 1u);
  ASSERT_EQ(b.chunks_size(), 2);
  EXPECT_EQ(b.chunks(0).chunk_seq(), 100u);  // In arrival order.
  EXPECT_EQ(b.chunks(1).chunk_seq(), 200u);
  const OnPolicyServerStats& s = f.server.stats();
  EXPECT_EQ(s.batches, 1u);
  EXPECT_EQ(s.received_steps, 10u);
  EXPECT_EQ(s.buffer.served_steps, 10u);
  EXPECT_EQ(s.ledger.served, 2u);
  EXPECT_TRUE(s.ledger.Balances());
  EXPECT_EQ(f.server.learner_version(), 3u);
}

TEST(OnPolicyServerTest, BadStaleAndAheadChunksAreCountedByReasonAndTheLedgerBalances) {
  OnPolicyFixture f;
  f.inbox.requests.push_back(Request("learner-0", 1, 1000, 5));  // Never filled: everything stays queued.
  f.server.RunOnce();
  auto good = Chunks(1, 5, 5, 1);
  auto nan = Chunks(1, 5, 5, 2);
  nan[0].set_rewards(0, std::nanf(""));
  auto foreign = Chunks(1, 5, 5, 3);
  foreign[0].set_run_id("someone-else");
  f.Arrive(good);
  f.Arrive(nan);
  f.Arrive(foreign);
  f.Arrive(Chunks(1, 5, 2, 4));  // Acted with version 2: more than one behind 5.
  f.Arrive(Chunks(1, 5, 9, 5));  // Acted with a version the learner has not made.
  f.server.RunOnce();
  const OnPolicyServerStats& s = f.server.stats();
  EXPECT_EQ(s.ledger.received, 5u);
  EXPECT_EQ(s.ledger.rejected, 3u);
  EXPECT_EQ(s.rejected.at(reject::kNonFinite), 1u);
  EXPECT_EQ(s.rejected.at(reject::kVersionAhead), 1u);
  EXPECT_EQ(s.rejected.size(), 3u);  // And the foreign run's, under its own reason.
  EXPECT_EQ(s.rejected.count(reject::kForeignRun), 1u);
  EXPECT_EQ(s.rejected_steps, 15u);
  EXPECT_EQ(s.ledger.dropped_stale, 1u);
  EXPECT_EQ(s.buffer.dropped_stale_steps, 5u);
  EXPECT_EQ(s.ledger.queued, 1u);  // The good one is kept.
  EXPECT_TRUE(s.ledger.Balances()) << s.ledger.received << " vs " << s.ledger.Accounted();
}

TEST(OnPolicyServerTest, AnOffPolicyLearnersRequestIsRefusedByNameAndItsVersionNotCounted) {
  OnPolicyFixture f;
  f.Arrive(Chunks(1, 5, 1, 1));
  const proto::SampleRequest episodes = EpisodesRequest("qmix-learner", 7, 32, 900);  // A QMIX learner counts updates.
  f.inbox.requests = {episodes, Request("learner-0", 1, 0, 1)};
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 2u);  // Both answered, with their reasons, no data.
  for (const proto::SampleBatch& b : f.outbox.batches) EXPECT_EQ(b.chunks_size(), 0);
  EXPECT_EQ(f.outbox.batches[0].learner_id(), "qmix-learner");
  EXPECT_EQ(f.outbox.batches[0].request_id(), 7u);
  EXPECT_NE(f.outbox.batches[0].error().find("asks for 32 whole episodes, as an off-policy learner"), std::string::npos)
      << f.outbox.batches[0].error();
  EXPECT_EQ(f.outbox.batches[1].error(), "asks for 0 env steps");
  EXPECT_EQ(f.server.stats().requests.refused, 2u);
  EXPECT_EQ(f.server.stats().batches, 0u);
  EXPECT_FALSE(f.server.learner_version().has_value()) << "a refused request's version moves no lag window";
  f.inbox.requests.push_back(Request("learner-0", 2, 5, 1));
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 3u);
  EXPECT_FALSE(f.outbox.batches[2].has_error());
  EXPECT_EQ(f.outbox.batches[2].chunks_size(), 1) << "the chunk that arrived first was kept, not dropped stale";
  EXPECT_TRUE(f.server.stats().ledger.Balances());
}

// A learner killed at version 57 comes back from its checkpoint at 40, under a
// new id; the dead one's version sets the lag window (lag 1) only until it has
// been silent OnPolicyServer::kLearnerSilence longer than the newest request.
TEST(OnPolicyServerTest, ALearnerResumedFromAnOlderCheckpointGetsBatchesOnceTheDeadOnesVersionLapses) {
  OnPolicyFixture f;
  f.inbox.requests.push_back(Request("learner-0-100", 1, 5, 57));
  f.Arrive(Chunks(1, 5, 57, 1));
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 1u);
  f.now += std::chrono::seconds(3);  // Dies; its successor resumes at 40 and asks.
  f.inbox.requests.push_back(Request("learner-0-200", 1, 5, 40));
  f.Arrive(Chunks(1, 5, 40, 2));
  f.server.RunOnce();
  EXPECT_EQ(f.outbox.batches.size(), 1u) << "version 40 is stale beside 57 while 57 still counts";
  EXPECT_EQ(f.server.learner_version(), 57u);
  EXPECT_EQ(f.server.stats().ledger.dropped_stale, 1u);
  f.now += OnPolicyServer::kLearnerSilence;  // The successor re-sends its request every second.
  f.inbox.requests.push_back(Request("learner-0-200", 1, 5, 40));
  f.server.RunOnce();
  EXPECT_EQ(f.server.learner_version(), 40u) << "the dead learner no longer counts";
  f.Arrive(Chunks(1, 5, 40, 3));
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 2u);
  EXPECT_EQ(f.outbox.batches[1].learner_id(), "learner-0-200");
  EXPECT_EQ(f.outbox.batches[1].chunks(0).policy_version(), 40u);
  EXPECT_TRUE(f.server.stats().ledger.Balances());
}

// A learner killed while it waited leaves its request behind; its successor
// (a new id) must get the next batch, not the dead one, which nobody reads.
TEST(OnPolicyServerTest, ADeadLearnersWaitingRequestExpiresInsteadOfTakingTheNextBatch) {
  OnPolicyFixture f;
  f.inbox.requests.push_back(Request("learner-0-100", 1, 5, 7));
  f.server.RunOnce();
  f.now += PendingRequests::kSilence + std::chrono::seconds(1);  // Dies; its successor resumes and asks.
  f.inbox.requests.push_back(Request("learner-0-200", 1, 5, 7));
  f.Arrive(Chunks(1, 5, 7, 1));
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 1u);
  EXPECT_EQ(f.outbox.batches[0].learner_id(), "learner-0-200");
  EXPECT_EQ(f.server.stats().requests.dropped_silent, 1u);
  EXPECT_TRUE(f.server.stats().ledger.Balances());
}

// learner-0's request 1 for 5 steps at version 7, and a chunk for it: true if
// that one batch went out.
bool ServeLearnersFirstRequest(OnPolicyFixture& f) {
  f.inbox.requests.push_back(Request("learner-0", 1, 5, 7));
  f.Arrive(Chunks(1, 5, 7, 1));
  f.server.RunOnce();
  return f.outbox.batches.size() == 1u;
}

// A learner timed out and asked again under the same id just as its batch left:
// it takes that batch; the re-sent request must not take another, which it
// would skip as stale once it has moved on to its next request.
TEST(OnPolicyServerTest, ARequestReSentAfterItWasServedTakesNoSecondBatch) {
  OnPolicyFixture f;
  ASSERT_TRUE(ServeLearnersFirstRequest(f));
  f.inbox.requests.push_back(Request("learner-0", 1, 5, 7));
  f.Arrive(Chunks(1, 5, 7, 2));
  f.server.RunOnce();
  EXPECT_EQ(f.outbox.batches.size(), 1u);
  EXPECT_EQ(f.server.stats().requests.dropped_repeat, 1u);
  EXPECT_EQ(f.server.stats().ledger.queued, 1u) << "the chunk waits for the learner's next request";
  f.inbox.requests.push_back(Request("learner-0", 2, 5, 8));
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 2u);
  EXPECT_EQ(f.outbox.batches[1].request_id(), 2u);
  EXPECT_TRUE(f.server.stats().ledger.Balances());
}

// A send that blocked (a congested stream) is when re-sends cross their batch:
// the silence a repeat is judged by runs from when the batch left, not from
// when the server picked the request.
TEST(OnPolicyServerTest, ARequestReSentWhileItsBatchWasBlockedInTheSendTakesNoSecondBatch) {
  OnPolicyFixture f;
  f.outbox.while_sending = [&f] { f.now += PendingRequests::kSilence + std::chrono::seconds(3); };
  ASSERT_TRUE(ServeLearnersFirstRequest(f));
  f.outbox.while_sending = nullptr;
  f.now += std::chrono::seconds(1);
  f.inbox.requests.push_back(Request("learner-0", 1, 5, 7));
  f.Arrive(Chunks(1, 5, 7, 2));
  f.server.RunOnce();
  EXPECT_EQ(f.outbox.batches.size(), 1u);
  EXPECT_EQ(f.server.stats().requests.dropped_repeat, 1u);
}

// The bus lost a batch (DDS reliability has limits): its learner, still
// asking under the same id once the silence has passed, is served again.
TEST(OnPolicyServerTest, ALearnerStillAskingForABatchTheBusLostIsServedAgain) {
  OnPolicyFixture f;
  ASSERT_TRUE(ServeLearnersFirstRequest(f));
  f.now += PendingRequests::kSilence + std::chrono::seconds(1);
  f.inbox.requests.push_back(Request("learner-0", 1, 5, 7));
  f.Arrive(Chunks(1, 5, 7, 2));
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 2u);
  EXPECT_EQ(f.outbox.batches[1].request_id(), 1u);
  EXPECT_EQ(f.server.stats().requests.dropped_repeat, 0u);
  EXPECT_TRUE(f.server.stats().ledger.Balances());
}

TEST(LearnerVersionsTest, LearnersOfOneGroupAllCountAndALiveOnesVersionNeverLapses) {
  LearnerVersions versions(std::chrono::seconds(10));
  const auto t0 = LearnerVersions::Clock::time_point() + std::chrono::hours(1);
  versions.Heard("learner-0-1", 5, t0);
  versions.Heard("learner-1-2", 6, t0 + std::chrono::seconds(1));  // Ranks of one group, a version apart.
  EXPECT_EQ(versions.current(), 6u);
  versions.Heard("learner-0-1", 7, t0 + std::chrono::seconds(2));
  EXPECT_EQ(versions.current(), 7u);
  // One learner alone, its updates far apart: its own requests keep it counted.
  versions.Heard("learner-0-1", 8, t0 + std::chrono::seconds(60));
  EXPECT_EQ(versions.current(), 8u) << "learner-1-2 lapsed, learner-0-1 is the newest request";
  versions.Heard("learner-0-1", 9, t0 + std::chrono::seconds(120));
  EXPECT_EQ(versions.current(), 9u);
}

TEST(OnPolicyServerTest, ABatchTheBusCouldNotTakeIsLostCountedAndTheRequestStays) {
  OnPolicyFixture f;
  f.inbox.requests.push_back(Request("learner-0", 1, 5, 1));
  f.Arrive(Chunks(1, 5, 1, 1));
  f.outbox.accept = false;
  f.server.RunOnce();
  EXPECT_EQ(f.server.stats().ledger.lost_unsent, 1u);
  EXPECT_EQ(f.server.stats().batches, 0u);
  f.outbox.accept = true;
  f.Arrive(Chunks(1, 5, 1, 2));
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 1u);  // The same request, served from fresh chunks.
  EXPECT_EQ(f.outbox.batches[0].request_id(), 1u);
  EXPECT_EQ(f.outbox.batches[0].chunks(0).chunk_seq(), 200u);
  EXPECT_TRUE(f.server.stats().ledger.Balances());
}

TEST(OnPolicyServerTest, LearnersAreServedInTheOrderTheyFirstAsked) {
  OnPolicyFixture f;
  f.inbox.requests = {Request("learner-1", 1, 5, 1), Request("learner-0", 1, 5, 1)};
  f.server.RunOnce();
  f.Arrive(Chunks(2, 5, 1, 1));
  f.server.RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 2u);
  EXPECT_EQ(f.outbox.batches[0].learner_id(), "learner-1");
  EXPECT_EQ(f.outbox.batches[1].learner_id(), "learner-0");
  EXPECT_NE(f.outbox.batches[0].chunks(0).chunk_seq(), f.outbox.batches[1].chunks(0).chunk_seq());  // No chunk twice.
}

// Actor "actor-1" (2 envs × 5 steps a round) reports it has done nothing yet,
// learner-0 asks for 10 steps, one pass; returns the report, to send again.
proto::CreditRequest ActorReportsAndALearnerAsks(OnPolicyFixture& f) {
  proto::CreditRequest a;
  a.set_run_id("r1");
  a.set_actor_id("actor-1");
  a.set_incarnation(42);
  a.set_round_steps(10);
  f.inbox.credit.push_back(a);
  f.inbox.requests.push_back(Request("learner-0", 1, 10, 0));
  f.server.RunOnce();
  return a;
}

TEST(OnPolicyServerTest, ActorsGetCreditForTheWaitingRequestAndOneBatchAhead) {
  OnPolicyFixture f;
  ActorReportsAndALearnerAsks(f);
  ASSERT_FALSE(f.outbox.credit.empty());
  const proto::ActorCredit& grant = f.outbox.credit.back();
  ASSERT_EQ(grant.grants_size(), 1);
  EXPECT_EQ(grant.grants(0).actor_id(), "actor-1");
  EXPECT_EQ(grant.grants(0).rounds_allowed(), 2u);  // The request's 10 steps and prefetch_batches (1) × 10.
  EXPECT_EQ(f.server.stats().credit.actors_live, 1u);
  EXPECT_EQ(f.server.stats().credit.outstanding_steps, 20u);
  // Unchanged plans are re-sent once a second, not on every pass.
  const size_t sent = f.outbox.credit.size();
  f.server.RunOnce();
  EXPECT_EQ(f.outbox.credit.size(), sent);
  f.now += std::chrono::milliseconds(1001);
  f.server.RunOnce();
  EXPECT_EQ(f.outbox.credit.size(), sent + 1);
}

// A chunk whose num_steps its arrays do not bear out (forged, or another
// run's) pays off none of its actor's debt, or the actor would go unpaced; a
// well-formed one rejected for what it holds (NaN) still arrived.
TEST(OnPolicyServerTest, OnlyChunksOfTheRunWhoseSizeIsTheirOwnSettleCredit) {
  OnPolicyFixture f;
  ActorReportsAndALearnerAsks(f);
  ASSERT_EQ(f.server.stats().credit.outstanding_steps, 20u);
  proto::TrajectoryChunk forged = Chunks(1, 5, 0, 1)[0];
  forged.set_num_steps(4000000000u);
  proto::TrajectoryChunk foreign = Chunks(1, 5, 0, 2)[0];
  foreign.set_run_id("another-run");
  proto::TrajectoryChunk nan = Chunks(1, 5, 0, 3)[0];
  nan.set_rewards(0, std::nanf(""));
  f.Arrive({forged, foreign, nan});
  f.server.RunOnce();
  EXPECT_EQ(f.server.stats().ledger.rejected, 3u);
  // Nothing stored, the learner still waits: a third round granted, 30 steps, of which the NaN chunk's 5 arrived.
  EXPECT_EQ(f.outbox.credit.back().grants(0).rounds_allowed(), 3u);
  EXPECT_EQ(f.server.stats().credit.outstanding_steps, 25u);
}

// An actor stepped its two rounds but one chunk never arrived (its send
// failed): once its reports have said so for a while, the lost steps are
// written off and counted, and it is granted again instead of waiting for good.
TEST(OnPolicyServerTest, StepsAnActorReportedButThatNeverArrivedAreWrittenOffAndCreditFlowsAgain) {
  OnPolicyFixture f;
  proto::CreditRequest a = ActorReportsAndALearnerAsks(f);
  ASSERT_EQ(f.outbox.credit.back().grants(0).rounds_allowed(), 2u);
  std::vector<proto::TrajectoryChunk> chunks = Chunks(2, 5, 0, 1);
  chunks.pop_back();  // Lost: 5 of the 20 steps never arrive.
  f.Arrive(chunks);
  f.Arrive(Chunks(2, 5, 0, 2));
  a.set_rounds_done(2);  // It waits for credit now, reporting every 250 ms.
  for (int i = 0; i < 12; ++i) {
    f.inbox.credit.push_back(a);
    f.server.RunOnce();
    f.now += std::chrono::milliseconds(250);
  }
  EXPECT_EQ(f.server.stats().credit.written_off_steps, 5u);
  EXPECT_EQ(f.server.stats().credit.outstanding_steps, 10u) << "the learner took 10; one round owed for the prefetch";
  EXPECT_EQ(f.outbox.credit.back().grants(0).rounds_allowed(), 3u);
}

// ---- Off-policy ----

proto::ExperimentConfig OffPolicyConfig() {
  proto::ExperimentConfig c = config::DefaultConfig();
  c.set_run_id("r1");
  c.set_task(proto::NAVIGATION);
  c.set_algorithm(proto::QMIX);
  c.mutable_off_policy()->set_batch_episodes(2);
  c.mutable_off_policy()->set_buffer_episodes(8);
  return c;
}

std::vector<proto::TrajectoryChunk> Episodes(int n, uint64_t seed) {
  sim::EnvOptions options;
  options.episode_length = 10;
  rollout::EpisodeCollector collector(proto::NAVIGATION, options, n, seed);
  std::mt19937_64 rng(seed);
  rollout::EpisodeStats stats;
  auto episodes = collector.Collect(nullptr, rollout::Exploration::Uniform(), rng, &stats);
  for (auto& e : episodes) e.set_run_id("r1");
  return episodes;
}

struct OffPolicyFixture {
  // With `saves`, the table is saved to and restored from it.
  explicit OffPolicyFixture(TableCheckpoints* saves = nullptr, const proto::ExperimentConfig& c = OffPolicyConfig()) {
    sim::EnvOptions options = sim::EnvOptionsFromConfig(c);
    options.episode_length = 10;
    server = std::make_unique<OffPolicyServer>(c, sim::MakeTaskSpec(c.task(), options), &inbox, &outbox, saves,
                                               [this] { return now; });
  }
  Clock::time_point now = Clock::time_point() + std::chrono::hours(1);
  FakeInbox inbox;
  FakeOutbox outbox;
  std::unique_ptr<OffPolicyServer> server;
};

TEST(OffPolicyServerTest, SamplesWholeEpisodesOnceTheTableHoldsABatch) {
  OffPolicyFixture f;
  const proto::SampleRequest r = EpisodesRequest("learner-0", 1, 2, 0);
  f.inbox.requests.push_back(r);
  for (const auto& e : Episodes(1, 1)) f.inbox.chunks.push_back(e);
  f.server->RunOnce();
  EXPECT_TRUE(f.outbox.batches.empty());  // One episode: below the table's minimum (a batch).
  for (const auto& e : Episodes(1, 2)) f.inbox.chunks.push_back(e);
  f.server->RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 1u);
  EXPECT_EQ(f.outbox.batches[0].chunks_size(), 2);
  EXPECT_FALSE(f.outbox.batches[0].has_error());
  EXPECT_EQ(f.outbox.batches[0].inserted_steps(), 20u);
  const OffPolicyServerStats& s = f.server->stats();
  EXPECT_EQ(s.inserted, 2u);
  EXPECT_EQ(s.served, 2u);
  EXPECT_EQ(s.batches, 1u);
  EXPECT_DOUBLE_EQ(s.size_steps, 20.0);
  EXPECT_EQ(s.ledger.received, 2u);
  EXPECT_EQ(s.ledger.stored, 2u);
  EXPECT_TRUE(s.ledger.Balances());
}

TEST(OffPolicyServerTest, ADeadLearnersWaitingRequestExpiresInsteadOfTakingTheNextBatch) {
  OffPolicyFixture f;
  const proto::SampleRequest dead = EpisodesRequest("learner-0-100", 1, 2, 0);
  f.inbox.requests.push_back(dead);
  for (const auto& e : Episodes(1, 1)) f.inbox.chunks.push_back(e);
  f.server->RunOnce();
  f.now += PendingRequests::kSilence + std::chrono::seconds(1);
  const proto::SampleRequest successor = EpisodesRequest("learner-0-200", 1, 2, 0);
  f.inbox.requests.push_back(successor);
  for (const auto& e : Episodes(1, 2)) f.inbox.chunks.push_back(e);
  f.server->RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 1u);
  EXPECT_EQ(f.outbox.batches[0].learner_id(), "learner-0-200");
  EXPECT_EQ(f.server->stats().requests.dropped_silent, 1u);
}

TEST(OffPolicyServerTest, AnEpisodeTakenAlreadyIsRefusedAsADuplicateAndTheLedgerBalances) {
  OffPolicyFixture f;
  const auto episodes = Episodes(3, 4);
  for (const auto& e : episodes) f.inbox.chunks.push_back(e);
  f.inbox.chunks.push_back(episodes[1]);  // The same bytes again (a redelivery, or a replayed save).
  auto cut = Episodes(1, 5);
  cut[0].set_num_steps(cut[0].num_steps() - 1);
  f.inbox.chunks.push_back(cut[0]);
  f.server->RunOnce();
  const OffPolicyServerStats& s = f.server->stats();
  EXPECT_EQ(s.inserted, 3u);
  EXPECT_EQ(s.rejected.at(reject::kDuplicate), 1u);
  EXPECT_EQ(s.ledger.received, 5u);
  EXPECT_EQ(s.ledger.duplicate, 1u);
  EXPECT_EQ(s.ledger.rejected, 1u);
  EXPECT_EQ(s.ledger.stored, 3u);
  EXPECT_TRUE(s.ledger.Balances()) << s.ledger.received << " vs " << s.ledger.Accounted();
  // The table is bounded at 8: evictions keep the balance.
  for (const auto& e : Episodes(9, 6)) f.inbox.chunks.push_back(e);
  f.server->RunOnce();
  EXPECT_EQ(f.server->stats().ledger.stored, 8u);
  EXPECT_EQ(f.server->stats().ledger.evicted, 4u);
  EXPECT_TRUE(f.server->stats().ledger.Balances());
}

TEST(OffPolicyServerTest, PiecesOfEpisodesAndImpossibleRequestsAreRefusedByName) {
  OffPolicyFixture f;
  auto cut = Episodes(1, 3);
  cut[0].set_num_steps(cut[0].num_steps() - 1);  // No longer a whole episode of the task's shape.
  f.inbox.chunks.push_back(cut[0]);
  const proto::SampleRequest none = EpisodesRequest("learner-0", 1, 0, 0);
  f.inbox.requests.push_back(none);
  f.server->RunOnce();
  ASSERT_EQ(f.server->stats().rejected.size(), 1u);
  EXPECT_EQ(f.server->stats().rejected.count(reject::kBadShape), 1u);  // Its arrays no longer fit its length.
  EXPECT_EQ(f.server->stats().inserted, 0u);
  ASSERT_EQ(f.outbox.batches.size(), 1u);  // Answered, with the reason.
  EXPECT_EQ(f.outbox.batches[0].error(), "asks for 0 episodes");
  EXPECT_EQ(f.server->stats().requests.refused, 1u);
  EXPECT_EQ(f.server->stats().batches, 0u);
  // A MAPPO learner's request (env steps) and one for more episodes than the table holds.
  f.inbox.requests = {Request("mappo-learner", 2, 3200, 4)};
  const proto::SampleRequest many = EpisodesRequest("learner-0", 3, 1000000, 0);
  f.inbox.requests.push_back(many);
  f.server->RunOnce();
  ASSERT_EQ(f.outbox.batches.size(), 3u);
  EXPECT_NE(f.outbox.batches[1].error().find("asks for 3200 env steps, as a MAPPO learner does"), std::string::npos)
      << f.outbox.batches[1].error();
  EXPECT_EQ(f.outbox.batches[1].learner_id(), "mappo-learner");
  EXPECT_NE(f.outbox.batches[2].error().find("asks for 1000000 episodes; this table serves 1 to"), std::string::npos)
      << f.outbox.batches[2].error();
  EXPECT_EQ(f.server->stats().requests.refused, 3u);
  EXPECT_EQ(f.server->stats().batches, 0u);
}

// ---- The table on disk (replay/table_checkpoint.h) ----

// A fresh folder per test; saves on every pass (every 1 µs).
struct SavedTable {
  explicit SavedTable(const std::string& name)
      : dir(::testing::TempDir() + "/replay-table-" + name + "-" + std::to_string(::getpid())) {
    std::filesystem::remove_all(dir);
  }
  ~SavedTable() { std::filesystem::remove_all(dir); }
  TableCheckpoints Saves(const std::string& run = "r1") const { return TableCheckpoints(dir, 1e-6, run, proto::NAVIGATION); }
  std::vector<std::string> Files(const std::string& ending) const {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() >= ending.size() && name.compare(name.size() - ending.size(), ending.size(), ending) == 0) {
        out.push_back(e.path().string());
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  std::string dir;
};

TEST(TableCheckpointsTest, ARestartedReplayResumesItsTableAndServesFromIt) {
  SavedTable t("resume");
  {
    TableCheckpoints saves = t.Saves();
    OffPolicyFixture f(&saves);
    for (const auto& e : Episodes(5, 7)) f.inbox.chunks.push_back(e);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    f.server->RunOnce();
    ASSERT_EQ(f.server->stats().size, 5u);
    for (int pass = 0; pass < 3; ++pass) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      f.server->RunOnce();
    }
    EXPECT_EQ(f.server->stats().saves.saves, 4u);
    EXPECT_EQ(f.server->stats().saves.last_episodes, 5u);
    EXPECT_EQ(f.server->stats().saves.failures, 0u);
  }
  EXPECT_EQ(t.Files(".pb").size(), 2u) << "the two newest saves are kept";
  TableCheckpoints saves = t.Saves();
  OffPolicyFixture restarted(&saves);  // No episode arrives: what it serves came from disk.
  EXPECT_EQ(restarted.server->stats().restored, 5u);
  // An episode of the save arriving again is not inserted twice.
  restarted.inbox.chunks.push_back(Episodes(5, 7)[2]);
  const proto::SampleRequest r = EpisodesRequest("learner-0", 1, 2, 0);
  restarted.inbox.requests.push_back(r);
  restarted.server->RunOnce();
  ASSERT_EQ(restarted.outbox.batches.size(), 1u);
  EXPECT_EQ(restarted.outbox.batches[0].chunks_size(), 2);
  EXPECT_FALSE(restarted.outbox.batches[0].has_error());
  const OffPolicyServerStats& s = restarted.server->stats();
  EXPECT_EQ(s.size, 5u);
  EXPECT_EQ(s.ledger.restored, 5u);
  EXPECT_EQ(s.ledger.duplicate, 1u);
  EXPECT_TRUE(s.ledger.Balances()) << s.ledger.received << " + " << s.ledger.restored << " vs " << s.ledger.Accounted();
}

TEST(TableCheckpointsTest, ADamagedNewestSaveIsSetAsideAndTheOneBeforeItRead) {
  SavedTable t("damaged");
  {
    TableCheckpoints saves = t.Saves();
    OffPolicyFixture f(&saves);
    for (const auto& e : Episodes(3, 8)) f.inbox.chunks.push_back(e);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    f.server->RunOnce();  // Saves 3 episodes.
    for (const auto& e : Episodes(2, 9)) f.inbox.chunks.push_back(e);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    f.server->RunOnce();  // Saves 5.
  }
  const std::vector<std::string> files = t.Files(".pb");
  ASSERT_EQ(files.size(), 2u);
  std::string bytes = ReadWholeFile(files.back()).value();
  bytes[bytes.size() / 2] ^= 0x5a;  // One damaged byte in the newest.
  WriteFileAtomically(files.back(), bytes);
  TableCheckpoints saves = t.Saves();
  OffPolicyFixture restarted(&saves);
  EXPECT_EQ(restarted.server->stats().restored, 3u) << "the save before the damaged one";
  EXPECT_EQ(t.Files(".pb.unreadable").size(), 1u);
}

TEST(TableCheckpointsTest, AnotherRunsTableIsRefusedByNameAndBadSavedEpisodesAreCheckedAgain) {
  SavedTable t("foreign");
  proto::ReplayTableCheckpoint saved;
  saved.set_run_id("r1");
  saved.set_task(proto::NAVIGATION);
  for (const auto& e : Episodes(3, 10)) *saved.add_episodes() = e;
  saved.mutable_episodes(1)->set_rewards(0, std::nanf(""));  // Damaged before it was sealed: the checks catch it.
  WriteSealedFile(t.dir, "table-", 1, SealMessage(saved, proto::ReplayTableCheckpoint::kPayloadSha256FieldNumber));
  {
    TableCheckpoints saves = t.Saves();
    OffPolicyFixture f(&saves);
    EXPECT_EQ(f.server->stats().restored, 2u);
    EXPECT_EQ(f.server->stats().rejected.count(reject::kNonFinite), 1u);
  }
  proto::ExperimentConfig other = OffPolicyConfig();
  other.set_run_id("r2");
  TableCheckpoints saves = t.Saves("r2");
  try {
    OffPolicyFixture f(&saves, other);
    FAIL() << "another run's table was taken";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("holds the table of run 'r1'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--checkpoint-dir"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pse::replay
