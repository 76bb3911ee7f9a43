// Data-parallel learners over c10d Gloo (learner/learner_group.h): ranks run
// as threads of this process (tests/util/learner_ranks.h).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <functional>
#include <thread>

#include "core/config/config.h"
#include "core/error.h"
#include "core/free_port.h"
#include "learner/learner_group.h"
#include "learner/mappo/mappo.h"
#include "nn/eigen_policy.h"
#include "rollout/rollout.h"
#include "tests/util/learner_ranks.h"
#include "tests/util/test_util.h"

namespace pse {
namespace {

using learner::LearnerGroup;
using learner::LearnerGroupOptions;
using testing::OnRanks;
using testing::RankOptions;

// proto/config.proto is the one place a default lives (tests/config_defaults_test.cc).
TEST(LearnerGroupTest, OptionsDefaultToTheConfigs) {
  const LearnerGroupOptions plain, from = learner::LearnerGroupOptionsFromConfig(config::DefaultConfig());
  EXPECT_EQ(plain.host, from.host);
  EXPECT_EQ(plain.port, from.port);
  EXPECT_EQ(plain.timeout, from.timeout);
}

// Every tensor of a snapshot, end to end.
// The data-parallel tests' navigation MAPPO: seed 5, `epochs` × `minibatches`.
proto::ExperimentConfig NavigationMappoSeed5(uint32_t epochs, uint32_t minibatches) {
  proto::ExperimentConfig config;
  config.set_task(proto::NAVIGATION);
  config.set_algorithm(proto::MAPPO);
  config.set_seed(5);
  config.mutable_mappo()->set_ppo_epochs(epochs);
  config.mutable_mappo()->set_num_minibatches(minibatches);
  return config;
}

torch::Tensor Flat(const proto::WeightsSnapshot& snapshot) {
  std::vector<float> values;
  for (const auto& t : snapshot.tensors()) values.insert(values.end(), t.data().begin(), t.data().end());
  return torch::tensor(values);
}

TEST(LearnerGroupTest, SumsTensorsAndGradientsOverRanks) {
  OnRanks(2, [](int rank, LearnerGroup& group) {
    EXPECT_EQ(group.size(), 2);
    EXPECT_EQ(group.rank(), rank);
    torch::Tensor t = torch::full({3}, static_cast<float>(rank + 1));
    group.Sum(t);
    EXPECT_TRUE(torch::equal(t, torch::full({3}, 3.f)));
    // Rank 1's parameter never had a gradient: it counts as zeros.
    torch::Tensor a = torch::zeros({2, 2}, torch::requires_grad()), b = torch::zeros({3}, torch::requires_grad());
    if (rank == 0) (a.sum() * 2 + b.sum()).backward();
    group.SumGradients({a, b});
    EXPECT_TRUE(torch::equal(a.grad(), torch::full({2, 2}, 2.f)));
    EXPECT_TRUE(torch::equal(b.grad(), torch::ones({3})));
    const double values[2] = {1.0 + rank * 2.0, 2.0 + rank * 2.0};  // 1, 2 | 3, 4.
    const LearnerGroup::Moments m = group.GlobalMoments(values, 2);
    EXPECT_DOUBLE_EQ(m.count, 4);
    EXPECT_DOUBLE_EQ(m.mean, 2.5);
    EXPECT_DOUBLE_EQ(m.mean_sq, 7.5);
    EXPECT_GT(group.collective_bytes(), 0u);
    EXPECT_EQ(group.BroadcastBytes(rank == 0 ? std::string("state\0bytes", 11) : "ignored"), std::string("state\0bytes", 11));
    EXPECT_TRUE(group.AllAgree(true));
    EXPECT_FALSE(group.AllAgree(rank == 0));
  });
}

TEST(LearnerGroupTest, ASingleLearnerLeavesEverythingAlone) {
  auto group = LearnerGroup::Single();
  EXPECT_FALSE(group->distributed());
  torch::Tensor t = torch::ones({2});
  group->Sum(t);
  EXPECT_TRUE(torch::equal(t, torch::ones({2})));
  const double v[2] = {1, 3};
  EXPECT_DOUBLE_EQ(group->GlobalMoments(v, 2).mean, 2.0);
}

TEST(LearnerGroupTest, BadMembershipAndAnAbsentRankAreClearErrors) {
  EXPECT_THROW(LearnerGroup::Join(RankOptions(2, 2, 29500)), Error);
  // Rank 1 of 2 with no rank 0 serving the store: refused within the timeout, naming the address.
  LearnerGroupOptions lonely = RankOptions(1, 2, FreeLoopbackPort());
  lonely.timeout = std::chrono::milliseconds(1500);
  try {
    LearnerGroup::Join(lonely);
    ADD_FAILURE() << "joined a group whose rank 0 does not exist";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(lonely.port)), std::string::npos) << e.what();
  }
}

TEST(RolloutSelectEnvsTest, TakesEachEnvsRowsInTheSameLayout) {
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 4, 3);
  std::mt19937_64 rng(2);
  rollout::EpisodeStats stats;
  proto::ExperimentConfig config;
  config.set_task(proto::NAVIGATION);
  const learner::MappoLearner policy(config, collector.spec());
  const rollout::RolloutBatch b = collector.Collect(nn::EigenPolicy::FromSnapshot(policy.Snapshot()), 5, rng, &stats);
  const rollout::RolloutBatch part = rollout::SelectEnvs(b, 2, 2);
  ASSERT_EQ(part.envs, 2);
  const int N = b.agents;
  for (int t = 0; t < 5; ++t) {
    for (int e = 0; e < 2; ++e) {
      EXPECT_TRUE(part.states.row(t * 2 + e).isApprox(b.states.row(t * 4 + 2 + e)));
      EXPECT_EQ(part.rewards((t * 2 + e) * N + 1), b.rewards((t * 4 + 2 + e) * N + 1));
      EXPECT_TRUE(part.obs.row((t * 2 + e) * N + 2).isApprox(b.obs.row((t * 4 + 2 + e) * N + 2)));
    }
  }
  EXPECT_TRUE(part.next_states.row(1).isApprox(b.next_states.row(3)));
  EXPECT_THROW(rollout::SelectEnvs(b, 3, 2), Error);
}

// `count` batches of 10 steps acted by a fresh learner's initial policy.
std::vector<rollout::RolloutBatch> BehaviourBatches(const proto::ExperimentConfig& config,
                                                    rollout::RolloutCollector& collector, int count) {
  std::mt19937_64 data_rng(8);
  rollout::EpisodeStats stats;
  learner::MappoLearner behaviour(config, collector.spec());
  std::vector<rollout::RolloutBatch> batches;
  for (int i = 0; i < count; ++i) {
    batches.push_back(collector.Collect(nn::EigenPolicy::FromSnapshot(behaviour.Snapshot()), 10, data_rng, &stats));
  }
  return batches;
}

// Each rank's parameters after it trained on its half of every batch's envs
// (stream seeded 3, `forced_element` as set_forced_augmentation; 0: none).
std::vector<torch::Tensor> TrainOnTwoRanks(const proto::ExperimentConfig& config, const sim::TaskSpec& spec,
                                           const std::vector<rollout::RolloutBatch>& batches,
                                           const symmetry::Lambdas& lambdas, int forced_element) {
  std::vector<torch::Tensor> ranks(2);
  // Built here, one after the other: initialisation draws from LibTorch's
  // process-wide generator, which two threads would interleave.
  std::vector<std::unique_ptr<learner::MappoLearner>> learners;
  for (int r = 0; r < 2; ++r) learners.push_back(std::make_unique<learner::MappoLearner>(config, spec));
  OnRanks(2, [&](int rank, LearnerGroup& group) {
    learner::MappoLearner& learner = *learners[static_cast<size_t>(rank)];
    learner.set_group(&group);
    if (forced_element != 0) learner.set_forced_augmentation(forced_element);
    std::mt19937_64 rank_rng(3);
    for (const auto& b : batches) {
      const auto [first, end] = learner::RankShare(b.envs, rank, 2);
      learner.Update(rollout::SelectEnvs(b, static_cast<int>(first), static_cast<int>(end - first)), lambdas, rank_rng);
    }
    ranks[static_cast<size_t>(rank)] = Flat(learner.Snapshot());
  });
  return ranks;
}

// Two ranks, each given half of every iteration's envs, end with the same
// parameters as one learner given the whole batch — with the reward and value
// normalisers, several minibatches, augmentation and the consistency loss on.
TEST(DataParallelMappoTest, TwoRanksOnHalvesMatchOneLearnerOnTheWhole) {
  proto::ExperimentConfig config = NavigationMappoSeed5(2, 3);
  config.mutable_mappo()->set_use_reward_norm(true);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 4, 3);
  const sim::TaskSpec spec = collector.spec();
  const std::vector<rollout::RolloutBatch> batches = BehaviourBatches(config, collector, 3);
  const symmetry::Lambdas lambdas = symmetry::Lambdas::Same(1.0, 0.5);

  proto::ExperimentConfig serial = config;  // The ranks run the critic on its own thread (the default); this one not.
  serial.mutable_mappo()->set_critic_thread(false);
  learner::MappoLearner whole(serial, spec);
  whole.set_forced_augmentation(1);
  std::mt19937_64 rng(3);
  for (const auto& b : batches) whole.Update(b, lambdas, rng);
  const torch::Tensor expected = Flat(whole.Snapshot());

  const std::vector<torch::Tensor> ranks = TrainOnTwoRanks(config, spec, batches, lambdas, 1);
  ASSERT_TRUE(ranks[0].defined() && ranks[1].defined());
  EXPECT_TRUE(torch::equal(ranks[0], ranks[1])) << "the ranks' parameters differ";
  EXPECT_LT((ranks[0] - expected).abs().max().item<float>(), 1e-5f);
  // And training moved them: the comparison is not between two initial states.
  EXPECT_GT((Flat(learner::MappoLearner(config, spec).Snapshot()) - expected).abs().max().item<float>(), 1e-3f);
}

// A gradient that is not finite on one rank is a non-finite sum on every
// rank: all skip that optimiser step together (a rank that stepped alone
// would leave the group for good), and their weights stay equal and finite.
TEST(DataParallelMappoTest, ANonFiniteGradientOnOneRankMakesEveryRankSkipTheStep) {
  proto::ExperimentConfig config = NavigationMappoSeed5(1, 1);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 4, 3);
  const sim::TaskSpec spec = collector.spec();
  const rollout::RolloutBatch batch = BehaviourBatches(config, collector, 1).at(0);
  std::vector<std::unique_ptr<learner::MappoLearner>> learners;
  for (int r = 0; r < 2; ++r) learners.push_back(std::make_unique<learner::MappoLearner>(config, spec));
  std::vector<torch::Tensor> weights(2);
  std::vector<int> skipped(2, -1);
  OnRanks(2, [&](int rank, LearnerGroup& group) {
    learner::MappoLearner& learner = *learners[static_cast<size_t>(rank)];
    learner.set_group(&group);
    const auto [first, end] = learner::RankShare(batch.envs, rank, 2);
    rollout::RolloutBatch mine = rollout::SelectEnvs(batch, static_cast<int>(first), static_cast<int>(end - first));
    if (rank == 1) mine.log_probs.setConstant(-1e30f);  // PPO's ratio overflows: this rank's actor gradient is NaN.
    std::mt19937_64 rng(3);
    skipped[static_cast<size_t>(rank)] = learner.Update(mine, symmetry::Lambdas::Same(0, 0), rng).skipped_steps;
    weights[static_cast<size_t>(rank)] = Flat(learner.Snapshot());
  });
  EXPECT_EQ(skipped[0], 1);  // The actor's one step, on both ranks; the critic's went.
  EXPECT_EQ(skipped[1], 1);
  ASSERT_TRUE(weights[0].defined() && weights[1].defined());
  EXPECT_TRUE(torch::isfinite(weights[0]).all().item<bool>());
  EXPECT_TRUE(torch::equal(weights[0], weights[1])) << "the ranks' parameters differ";
}

// The same with copies in place of samples (symmetry.augment IN_PLACE) and λ1
// below 1, so each epoch some states keep their sample and others take one of
// two elements' copies: the draw runs over every rank's states, and a rank
// must move its own rows to the blocks the whole batch's draw picked.
TEST(DataParallelMappoTest, TwoRanksInPlaceMatchOneLearnerOnTheWhole) {
  proto::ExperimentConfig config = NavigationMappoSeed5(2, 3);
  config.set_variant(proto::PSE);
  config.mutable_symmetry()->set_group(proto::SymmetryConfig::D4);
  config.mutable_symmetry()->set_augment(proto::SymmetryConfig::IN_PLACE);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 4, 3);
  const sim::TaskSpec spec = collector.spec();
  const std::vector<rollout::RolloutBatch> batches = BehaviourBatches(config, collector, 2);
  symmetry::Lambdas lambdas = symmetry::Lambdas::Same(0.2, 0);
  lambdas.element_augment = {0.6, 0, 0, 0.8, 0, 0, 0};  // rot90 and flip.
  lambdas.element_loss = std::vector<double>(7, 0);

  proto::ExperimentConfig serial = config;
  serial.mutable_mappo()->set_critic_thread(false);
  learner::MappoLearner whole(serial, spec);
  std::mt19937_64 rng(3);
  for (const auto& b : batches) EXPECT_TRUE(whole.Update(b, lambdas, rng).augmented);
  const torch::Tensor expected = Flat(whole.Snapshot());

  const std::vector<torch::Tensor> ranks = TrainOnTwoRanks(config, spec, batches, lambdas, 0);
  ASSERT_TRUE(ranks[0].defined() && ranks[1].defined());
  EXPECT_TRUE(torch::equal(ranks[0], ranks[1])) << "the ranks' parameters differ";
  EXPECT_LT((ranks[0] - expected).abs().max().item<float>(), 1e-5f);
  // And the copies mattered: training without them (λ = 0) ends elsewhere.
  learner::MappoLearner plain(serial, spec);
  std::mt19937_64 plain_rng(3);
  const symmetry::Lambdas none = symmetry::Lambdas::Same(0, 0);
  for (const auto& b : batches) plain.Update(b, none, plain_rng);
  EXPECT_GT((Flat(plain.Snapshot()) - expected).abs().max().item<float>(), 1e-4f);
}

// A NaN in one rank's batch: Update refuses on every rank alike (the other
// does not wait in a collective until the group times out), nothing moves,
// and the next good batches train both ranks to the same weights.
TEST(DataParallelMappoTest, OneRanksNaNBatchIsRefusedOnEveryRankAndTheGroupGoesOn) {
  proto::ExperimentConfig config;
  config.set_task(proto::NAVIGATION);
  config.set_algorithm(proto::MAPPO);
  config.set_seed(5);
  config.mutable_mappo()->set_ppo_epochs(1);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 2, 3);
  const sim::TaskSpec spec = collector.spec();
  std::mt19937_64 data_rng(8);
  rollout::EpisodeStats stats;
  learner::MappoLearner behaviour(config, spec);
  const rollout::RolloutBatch good = collector.Collect(nn::EigenPolicy::FromSnapshot(behaviour.Snapshot()), 10, data_rng, &stats);
  rollout::RolloutBatch poisoned = good;
  poisoned.rewards(3) = std::numeric_limits<float>::quiet_NaN();
  const symmetry::Lambdas lambdas = symmetry::Lambdas::Same(1.0, 0.5);
  std::vector<std::unique_ptr<learner::MappoLearner>> learners;
  for (int r = 0; r < 2; ++r) learners.push_back(std::make_unique<learner::MappoLearner>(config, spec));
  const torch::Tensor initial = Flat(learners[0]->Snapshot());
  std::vector<std::string> refusals(2);
  std::vector<torch::Tensor> after(2);
  OnRanks(2, [&](int rank, LearnerGroup& group) {
    learner::MappoLearner& learner = *learners[static_cast<size_t>(rank)];
    learner.set_group(&group);
    std::mt19937_64 rng(3);
    const auto started = std::chrono::steady_clock::now();
    try {
      learner.Update(rank == 1 ? poisoned : good, lambdas, rng);
    } catch (const Error& e) {
      refusals[static_cast<size_t>(rank)] = e.what();
    }
    // Refused at once, not after the group's 30 s timeout.
    EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(10)) << "rank " << rank;
    EXPECT_EQ(learner.iteration(), 0u) << "rank " << rank;
    learner.Update(good, lambdas, rng);
    after[static_cast<size_t>(rank)] = Flat(learner.Snapshot());
  });
  EXPECT_NE(refusals[1].find("NaN"), std::string::npos) << refusals[1];
  EXPECT_NE(refusals[0].find("another rank's batch was refused"), std::string::npos) << refusals[0];
  ASSERT_TRUE(after[0].defined() && after[1].defined());
  EXPECT_TRUE(torch::equal(after[0], after[1])) << "the ranks' parameters differ";
  EXPECT_GT((after[0] - initial).abs().max().item<float>(), 1e-4f) << "the good update trained";
}

// Not data-parallel, but the same question: does splitting an update change
// it? Navigation's actions are discrete (categorical), formation change's
// wheel speeds continuous (Gaussian): both consistency terms and log-probabilities.
class CriticThreadTest : public ::testing::TestWithParam<proto::Task> {
 protected:
  void SetUp() override {
    config_.set_task(GetParam());
    config_.set_algorithm(proto::MAPPO);
    config_.set_seed(6);
    config_.mutable_mappo()->set_ppo_epochs(3);
    config_.mutable_mappo()->set_num_minibatches(2);
    rollout::RolloutCollector collector(GetParam(), sim::EnvOptions{}, 4, 3);
    spec_ = collector.spec();
    std::mt19937_64 data_rng(9);
    rollout::EpisodeStats episode_stats;
    learner::MappoLearner behaviour(config_, spec_);
    for (int i = 0; i < 3; ++i) {
      batches_.push_back(collector.Collect(nn::EigenPolicy::FromSnapshot(behaviour.Snapshot()), 10, data_rng, &episode_stats));
    }
  }

  proto::ExperimentConfig With(bool critic_thread, double actor_rows_on_critic_thread) const {
    proto::ExperimentConfig c = config_;
    c.mutable_mappo()->set_critic_thread(critic_thread);
    c.mutable_mappo()->set_actor_rows_on_critic_thread(actor_rows_on_critic_thread);
    return c;
  }

  // Three PPO updates with augmentation and consistency both on: the parameters after.
  torch::Tensor Train(const proto::ExperimentConfig& c, std::vector<learner::UpdateStats>* stats) const {
    learner::MappoLearner learner(c, spec_);
    learner.set_forced_augmentation(2);
    std::mt19937_64 rng(4);
    const symmetry::Lambdas lambdas = symmetry::Lambdas::Same(1.0, 0.5);
    for (const auto& b : batches_) stats->push_back(learner.Update(b, lambdas, rng));
    return Flat(learner.Snapshot());
  }

  // Two imitation calls of two epochs on the batches' own actions.
  torch::Tensor Imitate(const proto::ExperimentConfig& c, std::vector<learner::ImitationStats>* stats) const {
    learner::MappoLearner learner(c, spec_);
    std::mt19937_64 rng(5);
    for (const auto& b : batches_) stats->push_back(learner.Imitate(b, 2, rng));
    return Flat(learner.Snapshot());
  }

  torch::Tensor Initial() const { return Flat(learner::MappoLearner(config_, spec_).Snapshot()); }

  proto::ExperimentConfig config_;
  sim::TaskSpec spec_;
  std::vector<rollout::RolloutBatch> batches_;
};

// The critic's passes on their own thread, every actor row on the actor's:
// the same parameters, bit for bit, and the same reported terms as one thread doing both.
TEST_P(CriticThreadTest, MatchesOneThreadBitForBit) {
  std::vector<learner::UpdateStats> one, two;
  const torch::Tensor serial = Train(With(false, 0), &one), split = Train(With(true, 0), &two);
  EXPECT_TRUE(torch::equal(serial, split)) << "max difference " << (serial - split).abs().max().item<float>();
  ASSERT_EQ(one.size(), two.size());
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].policy_loss, two[i].policy_loss);
    EXPECT_EQ(one[i].value_loss, two[i].value_loss);
    EXPECT_EQ(one[i].consistency_policy, two[i].consistency_policy);
    EXPECT_EQ(one[i].consistency_value, two[i].consistency_value);
    EXPECT_EQ(one[i].entropy, two[i].entropy);
    EXPECT_EQ(one[i].approx_kl, two[i].approx_kl);
    EXPECT_EQ(one[i].clip_fraction, two[i].clip_fraction);
    EXPECT_GT(one[i].consistency_value, 0.0);  // The consistency terms ran.
  }
  EXPECT_GT((Initial() - split).abs().max().item<float>(), 1e-3f);
}

// A share of the actor's rows on the critic's thread: both threads backward
// into the actor's gradients, which sum to the whole minibatch's, so the
// update is the one-thread update up to summation order; and a run with the
// split is reproducible bit for bit.
TEST_P(CriticThreadTest, ActorRowsOnTheCriticThreadGiveTheSameUpdate) {
  std::vector<learner::UpdateStats> one, split_stats, again_stats;
  const torch::Tensor serial = Train(With(false, 0), &one);
  const torch::Tensor split = Train(With(true, 0.35), &split_stats), again = Train(With(true, 0.35), &again_stats);
  EXPECT_FALSE(torch::equal(serial, split)) << "the split changed nothing: did the rows move?";
  EXPECT_LT((serial - split).abs().max().item<float>(), 1e-4f);
  EXPECT_TRUE(torch::equal(split, again)) << "a split run is not reproducible";
  ASSERT_EQ(one.size(), split_stats.size());
  for (size_t i = 0; i < one.size(); ++i) {
    const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-4 * (1 + std::abs(a)); };
    EXPECT_TRUE(near(one[i].policy_loss, split_stats[i].policy_loss)) << one[i].policy_loss << " " << split_stats[i].policy_loss;
    EXPECT_TRUE(near(one[i].value_loss, split_stats[i].value_loss));
    EXPECT_TRUE(near(one[i].consistency_policy, split_stats[i].consistency_policy));
    EXPECT_TRUE(near(one[i].entropy, split_stats[i].entropy)) << one[i].entropy << " " << split_stats[i].entropy;
    EXPECT_TRUE(near(one[i].approx_kl, split_stats[i].approx_kl));
    EXPECT_TRUE(near(one[i].clip_fraction, split_stats[i].clip_fraction));
    EXPECT_GT(split_stats[i].consistency_policy, 0.0);
  }
  EXPECT_GT((Initial() - split).abs().max().item<float>(), 1e-3f);

  // The warm start's imitation splits its actor rows the same way.
  std::vector<learner::ImitationStats> imitate_one, imitate_split, imitate_again;
  const torch::Tensor imitated = Imitate(With(false, 0), &imitate_one);
  const torch::Tensor imitated_split = Imitate(With(true, 0.35), &imitate_split);
  EXPECT_FALSE(torch::equal(imitated, imitated_split));
  EXPECT_LT((imitated - imitated_split).abs().max().item<float>(), 1e-4f);
  EXPECT_TRUE(torch::equal(imitated_split, Imitate(With(true, 0.35), &imitate_again)));
  ASSERT_EQ(imitate_one.size(), imitate_split.size());
  for (size_t i = 0; i < imitate_one.size(); ++i) {
    EXPECT_NEAR(imitate_one[i].action_loss, imitate_split[i].action_loss, 1e-4 * (1 + std::abs(imitate_one[i].action_loss)));
    EXPECT_EQ(imitate_one[i].value_loss, imitate_split[i].value_loss);  // The critic's passes did not change.
  }
  // Imitating with the critic on its lane and every actor row on the actor's thread stays bit for bit.
  std::vector<learner::ImitationStats> imitate_lane;
  EXPECT_TRUE(torch::equal(imitated, Imitate(With(true, 0), &imitate_lane)));
}

INSTANTIATE_TEST_SUITE_P(Tasks, CriticThreadTest, ::testing::Values(proto::NAVIGATION, proto::FORMATION_CHANGE));

}  // namespace
}  // namespace pse
