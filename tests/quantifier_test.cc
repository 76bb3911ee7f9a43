// The quantifier's core without DDS: the windowed estimator pse train and the
// service share (SymmetryWindow), and the service's loop (QuantifierLoop) with
// in-memory fakes for the trajectory stream, the weights topic, the estimate
// sink and the clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

#include "core/config/config.h"
#include "core/error.h"
#include "nn/eigen_policy.h"
#include "quantifier/quantifier_loop.h"
#include "quantifier/symmetry_window.h"
#include "rollout/chunks.h"
#include "rollout/episodes.h"
#include "rollout/rollout.h"
#include "rollout/sim_state_draw.h"
#include "rollout/symmetry_estimator.h"
#include "symmetry/estimate_check.h"
#include "sim/make_env.h"
#include "tests/util/fake_weights.h"
#include "tests/util/messages.h"

namespace pse::quantifier {
namespace {

using Clock = std::chrono::steady_clock;

proto::ExperimentConfig NavigationConfig() {
  proto::ExperimentConfig c = config::DefaultConfig();
  c.set_task(proto::NAVIGATION);
  c.set_run_id("q1");
  c.set_seed(3);
  c.mutable_symmetry()->set_window(8);
  c.mutable_symmetry()->set_publish_period_s(1.0);
  c.mutable_symmetry()->set_min_samples(1);  // The loop tests count from the first sample (one test sets more).
  return c;
}

// A rollout of `envs` navigation environments under a uniform policy, with
// simulator states recorded.
rollout::RolloutBatch Rollout(const proto::ExperimentConfig& c, int envs, int steps, uint64_t seed, int horizon = 1) {
  rollout::RolloutCollector collector(c.task(), sim::EnvOptionsFromConfig(c), envs, seed);
  collector.set_record_sim_states(true, horizon);
  const sim::TaskSpec& spec = collector.spec();
  const bool discrete = spec.action.num_actions > 0;
  const auto policy = nn::EigenPolicy::FromSnapshot(
      testing::ConstantPolicyWeights(1, spec.obs_dim, discrete ? spec.action.num_actions : spec.action.dim, discrete));
  std::mt19937_64 rng(seed);
  rollout::EpisodeStats stats;
  return collector.Collect(policy, steps, rng, &stats);
}

std::vector<proto::TrajectoryChunk> Chunks(const rollout::RolloutBatch& b) {
  rollout::ChunkOrigin origin;
  origin.run_id = "q1";
  origin.task = proto::NAVIGATION;
  return rollout::ChunksFromBatch(b, origin);
}

TEST(SymmetrySampleTest, AChunkAndItsBatchGiveTheSameSample) {
  const proto::ExperimentConfig c = NavigationConfig();
  const rollout::RolloutBatch b = Rollout(c, 3, 4, 1, /*horizon=*/2);
  const auto chunks = Chunks(b);
  for (int e = 0; e < 3; ++e) {
    SymmetrySample from_chunk;
    ASSERT_EQ(SampleOfChunk(chunks[static_cast<size_t>(e)], 2, &from_chunk), SampleRejection::kNone);
    const SymmetrySample from_batch = SampleOfBatch(b, e, 2);
    EXPECT_EQ(from_chunk.state.SerializeAsString(), from_batch.state.SerializeAsString());
    ASSERT_EQ(from_chunk.actions.size(), 2u);
    ASSERT_EQ(from_batch.actions.size(), 2u);
    for (size_t t = 0; t < 2; ++t) EXPECT_TRUE(from_chunk.actions[t].isApprox(from_batch.actions[t])) << e << " " << t;
  }
}

// With H > 1 the window may reach past the episode's end, where the rollout
// goes on from a reset: the sample keeps the actions up to that end only.
TEST(SymmetrySampleTest, AWindowStopsAtTheEpisodesEnd) {
  const proto::ExperimentConfig c = NavigationConfig();
  rollout::RolloutBatch b = Rollout(c, 2, 6, 3, /*horizon=*/3);
  const int step = b.sim_states[0].step;
  ASSERT_LE(step, 3);
  ASSERT_EQ(SampleOfBatch(b, 0, 3).actions.size(), 3u);  // No episode of 25 steps ends in 6.
  b.dones(step * b.envs + 0) = 1;  // As if env 0's episode ended after the state's own step.
  EXPECT_EQ(SampleOfBatch(b, 0, 3).actions.size(), 1u);
  EXPECT_EQ(SampleOfBatch(b, 1, 3).actions.size(), 3u);
  b.dones(step * b.envs + 0) = 0;
  b.dones((step + 1) * b.envs + 0) = 1;
  const SymmetrySample cut = SampleOfBatch(b, 0, 3);
  ASSERT_EQ(cut.actions.size(), 2u);
  const auto chunks = Chunks(b);
  SymmetrySample from_chunk;
  ASSERT_EQ(SampleOfChunk(chunks[0], 3, &from_chunk), SampleRejection::kNone);
  ASSERT_EQ(from_chunk.actions.size(), 2u);
  for (size_t t = 0; t < 2; ++t) EXPECT_TRUE(from_chunk.actions[t].isApprox(cut.actions[t])) << t;
  // A state kept at the chunk's last step (off-policy actors keep one anywhere in an episode): one
  // action left of H = 3, usable where the episode ends there.
  proto::TrajectoryChunk last = chunks[0];
  const int final_step = static_cast<int>(last.num_steps()) - 1;
  ASSERT_EQ(last.dones_size(), final_step + 1);
  last.mutable_sim_states(0)->set_step(static_cast<uint32_t>(final_step));
  last.set_dones(final_step, false);
  EXPECT_EQ(SampleOfChunk(last, 3, &from_chunk), SampleRejection::kTooShort);
  last.set_dones(final_step, true);
  ASSERT_EQ(SampleOfChunk(last, 3, &from_chunk), SampleRejection::kNone);
  EXPECT_EQ(from_chunk.actions.size(), 1u);
}

TEST(SymmetrySampleTest, ChunksWithoutAUsableStateAreNamed) {
  const auto chunks = Chunks(Rollout(NavigationConfig(), 1, 2, 1));
  SymmetrySample s;
  proto::TrajectoryChunk none = chunks[0];
  none.clear_sim_states();
  EXPECT_EQ(SampleOfChunk(none, 1, &s), SampleRejection::kNoState);
  EXPECT_EQ(SampleOfChunk(chunks[0], 3, &s), SampleRejection::kTooShort);
  proto::TrajectoryChunk beyond = chunks[0];
  beyond.mutable_sim_states(0)->set_step(2);  // A foreign chunk's state after its last step.
  EXPECT_EQ(SampleOfChunk(beyond, 1, &s), SampleRejection::kTooShort);
  proto::TrajectoryChunk huge = chunks[0];  // Sizes whose products overflow 32 bits.
  huge.set_num_steps(1u << 30);
  huge.mutable_sim_states(0)->set_step((1u << 30) - 1);
  huge.set_action_dim(1u << 20);
  EXPECT_EQ(SampleOfChunk(huge, 1, &s), SampleRejection::kBadState);
  proto::TrajectoryChunk wraps = chunks[0];  // 2^16 · 2^24 · 2^24 = 2^64: 0 in 64 bits, no actions needed.
  wraps.set_num_steps(1u << 16);
  wraps.set_num_agents(1u << 24);
  wraps.set_action_dim(1u << 24);
  wraps.mutable_sim_states(0)->set_step(0);
  wraps.clear_actions();
  wraps.clear_dones();
  EXPECT_EQ(SampleOfChunk(wraps, 1, &s), SampleRejection::kBadState) << "else a 2^48-float matrix is asked for";
  proto::TrajectoryChunk no_agents = chunks[0];
  no_agents.set_num_agents(0);
  EXPECT_EQ(SampleOfChunk(no_agents, 1, &s), SampleRejection::kBadState);
  proto::TrajectoryChunk short_dones = chunks[0];  // An end flag for some steps only.
  short_dones.mutable_dones()->RemoveLast();
  EXPECT_EQ(SampleOfChunk(short_dones, 1, &s), SampleRejection::kBadState);
  proto::TrajectoryChunk bad = chunks[0];
  bad.mutable_sim_states(0)->set_data("\xff\xff not a state");
  EXPECT_EQ(SampleOfChunk(bad, 1, &s), SampleRejection::kBadState);
  EXPECT_STREQ(RejectionName(SampleRejection::kBadState), "bad_state");

  rollout::RolloutBatch unrecorded = Rollout(NavigationConfig(), 1, 2, 1);
  unrecorded.sim_states.clear();
  EXPECT_THROW(SampleOfBatch(unrecorded, 0, 1), Error);
}

// The state a batch recorded for env `e` is the one that env was in before
// the recorded step: its global state there reads the batch's row.
void ExpectStateIsTheBatchsAtItsStep(const proto::ExperimentConfig& c, const rollout::RolloutBatch& b, int e) {
  const rollout::RecordedSimState& r = b.sim_states[static_cast<size_t>(e)];
  sim::Env env(sim::MakeTask(c.task(), sim::EnvOptionsFromConfig(c)), sim::EnvOptionsFromConfig(c));
  env.RestoreReseeded(r.state, 0);  // Recorded without the random stream: a pair reseeds it.
  Eigen::VectorXf state;
  env.State(&state);
  EXPECT_TRUE(state.transpose().isApprox(b.states.row(r.step * b.envs + e))) << "env " << e << " step " << r.step;
}

TEST(RecordedSimStateTest, StatesAreDrawnOverTheWholeRolloutNotOnlyAtItsStart) {
  // Rollouts as long as an episode start at a reset every time: D measured
  // only there never sees the states the policy reaches.
  const proto::ExperimentConfig c = NavigationConfig();
  const int steps = sim::Env(sim::MakeTask(c.task(), sim::EnvOptionsFromConfig(c)), sim::EnvOptionsFromConfig(c)).episode_length();
  rollout::RolloutCollector collector(c.task(), sim::EnvOptionsFromConfig(c), 16, 9);
  collector.set_record_sim_states(true);
  const auto policy = nn::EigenPolicy::FromSnapshot(testing::ConstantPolicyWeights(1, collector.spec().obs_dim));
  std::mt19937_64 rng(9);
  rollout::EpisodeStats stats;
  std::vector<int> per_step(static_cast<size_t>(steps), 0);
  for (int round = 0; round < 8; ++round) {
    const rollout::RolloutBatch b = collector.Collect(policy, steps, rng, &stats);
    ASSERT_EQ(b.sim_states.size(), 16u);
    for (int e = 0; e < 16; ++e) {
      const int t = b.sim_states[static_cast<size_t>(e)].step;
      ASSERT_GE(t, 0);
      ASSERT_LT(t, steps);
      ++per_step[static_cast<size_t>(t)];
      if (round == 0) ExpectStateIsTheBatchsAtItsStep(c, b, e);
    }
  }
  // 128 draws over 25 steps: most steps are hit, none holds a large share.
  int hit = 0;
  for (int n : per_step) {
    hit += n > 0;
    EXPECT_LT(n, 20);
  }
  EXPECT_GE(hit, 18);
}

TEST(RecordedSimStateTest, TheHorizonsActionsLieInTheRolloutAndDrawsAreSeeded) {
  const proto::ExperimentConfig c = NavigationConfig();
  auto steps_of = [&](uint64_t seed, int horizon) {
    rollout::RolloutCollector collector(c.task(), sim::EnvOptionsFromConfig(c), 32, seed);
    collector.set_record_sim_states(true, horizon);
    const auto policy = nn::EigenPolicy::FromSnapshot(testing::ConstantPolicyWeights(1, collector.spec().obs_dim));
    std::mt19937_64 rng(seed);
    rollout::EpisodeStats stats;
    const rollout::RolloutBatch b = collector.Collect(policy, 5, rng, &stats);
    std::vector<int> out;
    for (const auto& r : b.sim_states) out.push_back(r.step);
    for (int e = 0; e < 32; ++e) {
      const SymmetrySample s = SampleOfBatch(b, e, horizon);
      EXPECT_EQ(s.actions.size(), static_cast<size_t>(horizon));
      EXPECT_TRUE(s.actions[0].isApprox(b.actions.middleRows((out[static_cast<size_t>(e)] * 32 + e) * b.agents, b.agents)));
    }
    return out;
  };
  const std::vector<int> h3 = steps_of(1, 3);
  EXPECT_LE(*std::max_element(h3.begin(), h3.end()), 2);  // 5 steps, 3 actions: from step 0, 1 or 2.
  EXPECT_GT(*std::max_element(h3.begin(), h3.end()), 0);
  EXPECT_EQ(steps_of(1, 3), h3);  // The same seed draws the same steps…
  EXPECT_NE(steps_of(2, 3), h3);  // …another seed others.
  const std::vector<int> h5 = steps_of(1, 5);
  EXPECT_TRUE(std::all_of(h5.begin(), h5.end(), [](int t) { return t == 0; }));  // Only step 0 leaves 5 actions.
}

TEST(RecordedSimStateTest, WholeEpisodesKeepOneStateAtAnyOfTheirSteps) {
  const proto::ExperimentConfig c = NavigationConfig();
  rollout::EpisodeCollector collector(c.task(), sim::EnvOptionsFromConfig(c), 16, 4);
  collector.set_record_sim_states(true);
  std::mt19937_64 rng(4);
  rollout::EpisodeStats stats;
  std::vector<int> kept;
  for (int round = 0; round < 4; ++round) {
    for (const proto::TrajectoryChunk& chunk : collector.Collect(nullptr, rollout::Exploration::Uniform(), rng, &stats)) {
      ASSERT_EQ(chunk.sim_states_size(), 1);
      const int t = static_cast<int>(chunk.sim_states(0).step());
      ASSERT_LT(t, static_cast<int>(chunk.num_steps()));
      kept.push_back(t);
      proto::SimStateData data;
      ASSERT_TRUE(data.ParseFromString(chunk.sim_states(0).data()));
      EXPECT_FALSE(data.has_rng_state());  // ≈ 6 KB a chunk would carry for nothing: a pair reseeds it.
      sim::Env env(sim::MakeTask(c.task(), sim::EnvOptionsFromConfig(c)), sim::EnvOptionsFromConfig(c));
      env.RestoreReseeded(data, 0);
      Eigen::VectorXf state;
      env.State(&state);
      const int dim = static_cast<int>(chunk.state_dim());
      for (int k = 0; k < dim; ++k) ASSERT_FLOAT_EQ(state(k), chunk.states(t * dim + k)) << "step " << t;
      SymmetrySample s;
      EXPECT_EQ(SampleOfChunk(chunk, 1, &s), SampleRejection::kNone);
    }
  }
  EXPECT_GT(std::count_if(kept.begin(), kept.end(), [](int t) { return t > 0; }), 48);  // Of 64: not the resets.
}

TEST(RecordedSimStateTest, KeepingOneStateOfAnEpisodeLeavesEveryStepEquallyLikely) {
  constexpr int kSteps = 10, kEpisodes = 20000;
  std::vector<int> kept_at(kSteps, 0);
  for (uint64_t episode = 0; episode < kEpisodes; ++episode) {
    int kept = -1;
    for (int t = 0; t < kSteps; ++t) {
      if (rollout::KeepSimStateAt(7, 3, episode, t)) kept = t;
    }
    ASSERT_GE(kept, 0);  // Step 0 is always kept first.
    ++kept_at[static_cast<size_t>(kept)];
  }
  for (int t = 0; t < kSteps; ++t) EXPECT_NEAR(kept_at[static_cast<size_t>(t)], kEpisodes / kSteps, 200) << t;  // ±10 %.
}

TEST(SymmetryWindowTest, FlatNavigationIsSymmetricAndTheWindowIsBounded) {
  const proto::ExperimentConfig c = NavigationConfig();  // Level 0: equivariant dynamics.
  SymmetryWindow w(c, /*measure_delta=*/true);
  EXPECT_TRUE(w.empty());
  ASSERT_EQ(w.elements().size(), 3u);  // C4's rotations.
  const rollout::RolloutBatch b = Rollout(c, 12, 2, 2);
  for (int e = 0; e < 12; ++e) w.Measure(SampleOfBatch(b, e, 1));
  EXPECT_EQ(w.measured(), 12u);
  EXPECT_GT(w.D(), 0.99);
  const proto::SymmetryEstimate e = w.Estimate(/*k=*/200);
  ASSERT_EQ(e.per_element_size(), 3);
  for (const auto& el : e.per_element()) EXPECT_EQ(el.samples(), 8u);  // The window, not all 12.
  EXPECT_EQ(e.sample_count(), 24u);
  EXPECT_EQ(e.run_id(), "q1");
  EXPECT_EQ(e.learner_iteration(), 200u);
  EXPECT_EQ(e.regime(), proto::C1_PARTIAL);
  EXPECT_NEAR(e.lambda_augment(), e.d_mean() * std::exp(-c.symmetry().beta_augment() * 200), 1e-12);
  EXPECT_NEAR(e.lambda_loss(), e.d_mean() * std::exp(-c.symmetry().beta_loss() * 200), 1e-12);
  EXPECT_EQ(e.definition(), "state_change/shared");
  EXPECT_EQ(e.delta(), 0.0);  // Level 0: δ is not measured.
}

TEST(SymmetryWindowTest, BelowTheThresholdPseIsSwitchedOff) {
  proto::ExperimentConfig c = NavigationConfig();
  c.mutable_symmetry()->set_d_threshold(1.01);  // No D can reach it.
  SymmetryWindow w(c, false);
  w.Measure(SampleOfBatch(Rollout(c, 1, 1, 4), 0, 1));
  const proto::SymmetryEstimate e = w.Estimate(0);
  EXPECT_EQ(e.regime(), proto::C2_NONE);
  EXPECT_EQ(e.lambda_augment(), 0.0);
  EXPECT_EQ(e.lambda_loss(), 0.0);
}

TEST(SymmetryWindowTest, TerrainBreaksTheSymmetryAndDeltaIsMeasured) {
  proto::ExperimentConfig c = NavigationConfig();
  c.set_level(8);
  c.mutable_symmetry()->set_window(64);
  SymmetryWindow w(c, true);
  const rollout::RolloutBatch b = Rollout(c, 16, 1, 5);
  for (int e = 0; e < 16; ++e) w.Measure(SampleOfBatch(b, e, 1));
  SymmetryWindow flat(NavigationConfig(), true);
  const rollout::RolloutBatch fb = Rollout(NavigationConfig(), 16, 1, 5);
  for (int e = 0; e < 16; ++e) flat.Measure(SampleOfBatch(fb, e, 1));
  EXPECT_LT(w.D(), flat.D());
  EXPECT_GT(w.Estimate(0).delta(), 0.0);
}

// A window as long as the samples measured drops nothing: its ε, δ and D_eq3
// (pooled over the elements) are those of a window that keeps everything, as D is.
TEST(SymmetryWindowTest, EpsilonDeltaAndDEq3SpanTheWindowsSamplesLikeD) {
  proto::ExperimentConfig c = NavigationConfig();
  c.set_level(4);
  c.mutable_symmetry()->set_window(3);
  proto::ExperimentConfig long_window = c;
  long_window.mutable_symmetry()->set_window(100);
  SymmetryWindow w(c, true), all(long_window, true);
  const rollout::RolloutBatch b = Rollout(c, 3, 1, 11);
  for (int e = 0; e < 3; ++e) {
    w.Measure(SampleOfBatch(b, e, 1));  // Same seed, same calls: the same random draws.
    all.Measure(SampleOfBatch(b, e, 1));
  }
  const proto::SymmetryEstimate short_e = w.Estimate(0), long_e = all.Estimate(0);
  EXPECT_EQ(short_e.d_mean(), long_e.d_mean());
  ASSERT_GT(long_e.epsilon(), 0.0);
  ASSERT_GT(long_e.delta(), 0.0);
  EXPECT_EQ(short_e.epsilon(), long_e.epsilon());
  EXPECT_EQ(short_e.delta(), long_e.delta());
  EXPECT_EQ(short_e.d_eq3_mean(), long_e.d_eq3_mean());
}

TEST(SymmetryWindowTest, AStateOfAnotherTaskIsRefusedAndPushesNothing) {
  const proto::ExperimentConfig c = NavigationConfig();
  SymmetryWindow w(c, false);
  proto::ExperimentConfig other = c;
  other.set_task(proto::PREDATOR_PREY);
  rollout::RolloutCollector collector(other.task(), sim::EnvOptionsFromConfig(other), 1, 1);
  collector.set_record_sim_states(true);
  const auto policy = nn::EigenPolicy::FromSnapshot(testing::ConstantPolicyWeights(1, collector.spec().obs_dim));
  std::mt19937_64 rng(1);
  rollout::EpisodeStats stats;
  const rollout::RolloutBatch b = collector.Collect(policy, 1, rng, &stats);
  EXPECT_THROW(w.Measure(SampleOfBatch(b, 0, 1)), std::exception);
  EXPECT_TRUE(w.empty());
  EXPECT_EQ(w.Estimate(0).sample_count(), 0u);
}

// A forged saved state Bullet steps to inf (a velocity near the float
// limit): refused, so that no NaN sits in the window for the learner to refuse
// every estimate until it ages out.
TEST(SymmetryWindowTest, AStateThatStepsToANonFiniteDegreeIsRefusedAndPushesNothing) {
  proto::ExperimentConfig c = NavigationConfig();
  c.set_task(proto::FORMATION_CHANGE);  // Bullet's rigid bodies.
  SymmetryWindow w(c, false);
  const rollout::RolloutBatch b = Rollout(c, 1, 4, 1, /*horizon=*/1);
  SymmetrySample s = SampleOfBatch(b, 0, 1);
  ASSERT_GE(s.state.bodies_size(), 18);
  for (int i = 12; i < 15; ++i) s.state.set_bodies(i, 3e38f);  // Robot 0's linear velocity: one step, inf.
  try {
    w.Measure(s);
    ADD_FAILURE() << "measured";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite degree"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(w.empty());
}

TEST(SymmetryWindowTest, ASavedWindowRestoresExactlyAndGarbageIsRefused) {
  proto::ExperimentConfig c = NavigationConfig();
  c.set_level(4);
  SymmetryWindow w(c, false);
  const rollout::RolloutBatch b = Rollout(c, 6, 1, 7);
  for (int e = 0; e < 5; ++e) w.Measure(SampleOfBatch(b, e, 1));
  SymmetryWindow restored(c, false);
  restored.RestoreState(w.SaveState());
  EXPECT_EQ(restored.measured(), 5u);
  w.Measure(SampleOfBatch(b, 5, 1));  // Both measure the same next sample with their random streams.
  restored.Measure(SampleOfBatch(b, 5, 1));
  EXPECT_EQ(w.Estimate(3).SerializeAsString(), restored.Estimate(3).SerializeAsString());
  proto::ExperimentConfig shorter = c;  // Resumed with a smaller symmetry.window: the newest values it holds.
  shorter.mutable_symmetry()->set_window(2);
  SymmetryWindow trimmed(shorter, false);
  trimmed.RestoreState(w.SaveState());
  const proto::SymmetryEstimate trimmed_estimate = trimmed.Estimate(3);
  for (const auto& el : trimmed_estimate.per_element()) EXPECT_EQ(el.samples(), 2u);
  EXPECT_THROW(restored.RestoreState("not a window"), Error);
  proto::ExperimentConfig d4 = c;
  d4.mutable_symmetry()->set_group(proto::SymmetryConfig::D4);
  EXPECT_THROW(SymmetryWindow(d4, false).RestoreState(w.SaveState()), Error);  // 3 elements, not 7.
  std::string cut = w.SaveState();
  cut.resize(cut.size() / 2);
  EXPECT_THROW(restored.RestoreState(cut), Error);
  EXPECT_EQ(restored.measured(), 6u);  // A refused state changes nothing.
}

// ---- The loop, with fakes ----

class FakeChunks : public ChunkSource {
 public:
  void Poll(size_t max, const std::function<void(const proto::TrajectoryChunk&)>& each) override {
    for (size_t n = 0; n < max && !queue.empty(); ++n) {
      each(queue.front());
      queue.pop_front();
    }
  }
  std::deque<proto::TrajectoryChunk> queue;
};

using FakeWeights = testing::QueuedWeights;  // tests/util/fake_weights.h

class FakeSink : public EstimateSink {
 public:
  bool Publish(const proto::SymmetryEstimate& e) override {
    published.push_back(e);
    return accept;
  }
  std::vector<proto::SymmetryEstimate> published;
  bool accept = true;
};

struct LoopFixture {
  explicit LoopFixture(proto::ExperimentConfig config = NavigationConfig()) {
    QuantifierOptions o;
    o.config = std::move(config);
    o.now = [this] { return now; };
    o.on_weights_refused = [this](const std::string& reason, const std::string&) { refused.push_back(reason); };
    loop = std::make_unique<QuantifierLoop>(std::move(o), &chunks, &weights, &sink);
  }
  void Offer(int n, uint64_t seed) {
    for (const auto& c : Chunks(Rollout(NavigationConfig(), n, 1, seed))) chunks.queue.push_back(c);
  }
  Clock::time_point now = Clock::time_point() + std::chrono::hours(1);
  FakeChunks chunks;
  FakeWeights weights;
  FakeSink sink;
  std::vector<std::string> refused;
  std::unique_ptr<QuantifierLoop> loop;
};

TEST(QuantifierLoopTest, IdleUntilChunksComeThenMeasuresAtItsRateAndPublishesEachPeriod) {
  LoopFixture f;
  EXPECT_FALSE(f.loop->RunOnce());  // Nothing to measure: nothing published.
  EXPECT_TRUE(f.sink.published.empty());
  // window 8, period 1 s: max(1, 8 / 10) = 1 sample per second.
  EXPECT_DOUBLE_EQ(f.loop->samples_per_second(), 1.0);
  f.Offer(3, 1);
  EXPECT_TRUE(f.loop->RunOnce());
  EXPECT_EQ(f.loop->stats().samples, 1u);  // One is due now; the others wait their turn.
  ASSERT_EQ(f.sink.published.size(), 1u);
  EXPECT_EQ(f.sink.published[0].sample_count(), 3u);  // One sample × 3 rotations.
  EXPECT_GT(f.sink.published[0].created_unix_ms(), 0);
  EXPECT_FALSE(f.loop->RunOnce());  // Same instant: no sample due, the period not up.
  f.now += std::chrono::milliseconds(1000);
  EXPECT_TRUE(f.loop->RunOnce());
  EXPECT_EQ(f.loop->stats().samples, 2u);
  ASSERT_EQ(f.sink.published.size(), 2u);
  EXPECT_EQ(f.sink.published[1].sample_count(), 6u);
  EXPECT_EQ(f.loop->stats().published, 2u);
  EXPECT_EQ(f.loop->last_estimate().sample_count(), 6u);
}

// One state's D can fall on either side of d_threshold: the first estimate
// waits until the window holds symmetry.min_samples, then publishes at once.
TEST(QuantifierLoopTest, TheFirstEstimateWaitsForMinSamples) {
  proto::ExperimentConfig config = NavigationConfig();
  config.mutable_symmetry()->set_min_samples(3);
  LoopFixture f(config);
  f.Offer(5, 4);
  for (int second = 0; second < 2; ++second) {
    EXPECT_TRUE(f.loop->RunOnce());  // A sample a second (window 8, period 1 s).
    EXPECT_TRUE(f.sink.published.empty()) << "after " << f.loop->stats().samples << " samples";
    f.now += std::chrono::milliseconds(1000);
  }
  EXPECT_TRUE(f.loop->RunOnce());
  EXPECT_EQ(f.loop->stats().samples, 3u);
  ASSERT_EQ(f.sink.published.size(), 1u);
  EXPECT_EQ(f.sink.published[0].sample_count(), 9u);  // 3 samples × 3 rotations.
}

TEST(QuantifierLoopTest, KeepsOnlyTheNewestPendingSamples) {
  LoopFixture f;
  f.Offer(static_cast<int>(QuantifierLoop::kPending) + 4, 2);
  f.loop->RunOnce();
  EXPECT_EQ(f.loop->stats().samples_skipped, 4u);
  EXPECT_EQ(f.loop->stats().samples, 1u);
}

TEST(QuantifierLoopTest, LambdaFollowsTheLearnersIterationThroughTheGate) {
  LoopFixture f;
  proto::WeightsSnapshot w = testing::ExampleWeights(400);
  w.set_learner_iteration(400);
  f.weights.queue.push_back(w);
  f.Offer(1, 3);
  f.loop->RunOnce();
  ASSERT_EQ(f.sink.published.size(), 1u);
  const proto::SymmetryEstimate& e = f.sink.published[0];
  EXPECT_EQ(e.learner_iteration(), 400u);
  EXPECT_NEAR(e.lambda_augment(), e.d_mean() * std::exp(-0.001 * 400), 1e-12);
  // A forged snapshot of the learner's epoch, offered a second later with fresh chunks.
  const auto offer_forged = [&](uint64_t version, uint64_t iteration, uint64_t seed) {
    proto::WeightsSnapshot forged = w;
    forged.set_version(version);
    forged.set_learner_iteration(iteration);
    f.weights.queue.push_back(forged);
    f.now += std::chrono::seconds(1);
    f.Offer(1, seed);
    f.loop->RunOnce();
  };
  // One far ahead (a forged version) is refused: k stays.
  const uint64_t far = w.version() + NavigationConfig().services().max_version_jump() + 1;
  offer_forged(far, far, 4);
  ASSERT_EQ(f.refused.size(), 1u);
  EXPECT_EQ(f.refused[0], rollout::weights_refusal::kVersionJump);
  EXPECT_EQ(f.loop->stats().learner_iteration, 400u);
  EXPECT_EQ(f.sink.published.back().learner_iteration(), 400u);
  // So is the next version claiming a k past itself (within the jump bound,
  // it would have zeroed the published λ).
  offer_forged(w.version() + 1, 1u << 30, 5);
  ASSERT_EQ(f.refused.size(), 2u);
  EXPECT_EQ(f.refused[1], rollout::weights_refusal::kIterationAhead);
  EXPECT_EQ(f.sink.published.back().learner_iteration(), 400u);
  EXPECT_GT(f.sink.published.back().lambda_augment(), 0.5);
}

// A learner follows only estimates its own config would have made: a
// quantifier of another config under the run id answers another question.
TEST(QuantifierLoopTest, AnEstimateFitsOnlyTheConfigItWasMeasuredUnder) {
  LoopFixture f;
  f.Offer(1, 3);
  f.loop->RunOnce();
  ASSERT_EQ(f.sink.published.size(), 1u);
  const proto::SymmetryEstimate& e = f.sink.published[0];
  std::string detail;
  EXPECT_EQ(symmetry::CheckEstimateFits(e, rollout::ExpectedEstimateFromConfig(NavigationConfig()), &detail), "")
      << detail;
  proto::ExperimentConfig other = NavigationConfig();
  other.mutable_symmetry()->set_horizon(2);
  EXPECT_EQ(symmetry::CheckEstimateFits(e, rollout::ExpectedEstimateFromConfig(other), &detail), "other_config");
  EXPECT_NE(detail.find("horizon 1"), std::string::npos) << detail;
  other = NavigationConfig();
  other.mutable_symmetry()->set_twin_noise(proto::SymmetryConfig::INDEPENDENT);
  EXPECT_EQ(symmetry::CheckEstimateFits(e, rollout::ExpectedEstimateFromConfig(other), &detail), "other_config");
  EXPECT_NE(detail.find("state_change/independent"), std::string::npos) << detail;
  other = NavigationConfig();
  other.mutable_symmetry()->set_group(other.symmetry().group() == proto::SymmetryConfig::D4 ? proto::SymmetryConfig::C4
                                                                                           : proto::SymmetryConfig::D4);
  EXPECT_EQ(symmetry::CheckEstimateFits(e, rollout::ExpectedEstimateFromConfig(other), &detail), "other_config");
  EXPECT_NE(detail.find("group elements"), std::string::npos) << detail;
}

TEST(QuantifierLoopTest, BadMessagesAndFailedPublishesAreCountedAndTheLoopGoesOn) {
  LoopFixture f;
  auto chunks = Chunks(Rollout(NavigationConfig(), 2, 1, 5));
  chunks[0].mutable_sim_states(0)->set_data("\xff\xff not a state");
  proto::TrajectoryChunk no_state = chunks[1];
  no_state.clear_sim_states();
  proto::TrajectoryChunk wraps = chunks[1];  // What used to stop the service (bad_alloc).
  wraps.set_num_steps(1u << 16);
  wraps.set_num_agents(1u << 24);
  wraps.set_action_dim(1u << 24);
  wraps.clear_actions();
  wraps.clear_dones();
  proto::TrajectoryChunk other_level = chunks[1];
  other_level.set_level(4);
  for (const auto& c : {chunks[0], no_state, wraps, other_level, chunks[1]}) f.chunks.queue.push_back(c);
  f.sink.accept = false;
  f.loop->RunOnce();
  EXPECT_EQ(f.loop->stats().chunks_bad_state, 2u);
  EXPECT_EQ(f.loop->stats().chunks_no_state, 1u);
  EXPECT_EQ(f.loop->stats().chunks_other_config, 1u);
  EXPECT_EQ(f.loop->stats().samples, 1u);  // The good chunk's.
  EXPECT_EQ(f.loop->stats().publish_failed, 1u);
  f.sink.accept = true;
  f.now += std::chrono::seconds(1);
  f.Offer(1, 6);
  f.loop->RunOnce();
  EXPECT_EQ(f.loop->stats().published, 1u);
  EXPECT_EQ(f.loop->stats().samples, 2u);
}

}  // namespace
}  // namespace pse::quantifier
