// QMIX and the off-policy pieces: whole-episode collection, the padded episode
// batch and its copy under g, the shared TD terms, the monotonic mixer, and
// the learner's update, PSE terms and checkpoints.
#include <gtest/gtest.h>

#include "core/error.h"
#include "learner/offpolicy/episode_batch.h"
#include "learner/offpolicy/offpolicy_learner.h"
#include "learner/offpolicy/offpolicy_terms.h"
#include "learner/pse/augment.h"
#include "learner/pse/consistency.h"
#include "learner/offpolicy/train_state_archive.h"
#include "nn/eigen_policy.h"
#include "nn/qmix_mixer.h"
#include "rollout/episodes.h"
#include "sim/make_env.h"

namespace pse::learner {
namespace {

proto::ExperimentConfig QmixConfig(proto::Variant variant = proto::BASELINE) {
  proto::ExperimentConfig c;
  c.set_task(proto::NAVIGATION);
  c.set_algorithm(proto::QMIX);
  c.set_variant(variant);
  c.set_seed(3);
  c.mutable_off_policy()->add_hidden_sizes(32);
  return c;
}

std::vector<proto::TrajectoryChunk> RandomEpisodes(proto::Task task, int n, uint64_t seed, int episode_length = 0,
                                                   bool discrete_wheels = true) {
  sim::EnvOptions options;
  options.episode_length = episode_length;
  options.discrete_wheels = discrete_wheels;
  rollout::EpisodeCollector collector(task, options, n, seed);
  std::mt19937_64 rng(seed);
  rollout::EpisodeStats stats;
  return collector.Collect(nullptr, rollout::Exploration::Uniform(), rng, &stats);
}

TEST(EpisodeCollectorTest, EveryEpisodeIsWholeAndTheTimeLimitIsNoTerminal) {
  const auto episodes = RandomEpisodes(proto::NAVIGATION, 3, 1);
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  ASSERT_EQ(episodes.size(), 3u);
  for (const auto& e : episodes) {
    EXPECT_NO_THROW(rollout::CheckEpisode(e, spec));
    EXPECT_EQ(e.num_steps(), 25u);
    EXPECT_FALSE(e.terminal());  // Navigation ends at its time limit only: targets bootstrap there.
    EXPECT_EQ(e.episode_returns_size(), 1);
  }
  // The same seed gives the same episodes.
  EXPECT_EQ(RandomEpisodes(proto::NAVIGATION, 3, 1)[2].SerializeAsString(), episodes[2].SerializeAsString());
}

TEST(EpisodeCollectorTest, EpsilonGreedyTakesTheArgmaxAtZeroAndExploresAtOne) {
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  Eigen::MatrixXf q(3, 5);
  q << 0, 1, 5, 2, 3,  //
      9, 1, 2, 3, 4,   //
      0, 0, 0, 0, 7;
  std::mt19937_64 rng(1);
  const Eigen::MatrixXf greedy = rollout::ExploringActions(spec, q, rollout::Exploration::EpsilonGreedy(0.0), rng);
  EXPECT_EQ(greedy(0, 0), 2);
  EXPECT_EQ(greedy(1, 0), 0);
  EXPECT_EQ(greedy(2, 0), 4);
  int off_greedy = 0;
  for (int k = 0; k < 200; ++k) {
    off_greedy += rollout::ExploringActions(spec, q, rollout::Exploration::EpsilonGreedy(1.0), rng)(0, 0) != 2;
  }
  EXPECT_GT(off_greedy, 120);  // Uniform over 5: 4/5 of the draws are not the argmax.
}

TEST(EpisodeBatchTest, PadsToTheLongestEpisodeAndMasksThePadding) {
  auto episodes = RandomEpisodes(proto::NAVIGATION, 1, 2, /*episode_length=*/4);
  auto longer = RandomEpisodes(proto::NAVIGATION, 1, 3, /*episode_length=*/6);
  episodes.push_back(longer.front());
  episodes.front().set_terminal(true);  // As if the task had ended it.
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  const EpisodeBatch b = BatchFromEpisodes(episodes, spec);
  ASSERT_EQ(b.steps, 6);
  ASSERT_EQ(b.episodes, 2);
  const Eigen::VectorXf mask_expected = (Eigen::VectorXf(12) << 1, 1, 1, 1, 0, 0, 1, 1, 1, 1, 1, 1).finished();
  EXPECT_EQ(b.mask, mask_expected);
  EXPECT_EQ(b.terminal(3), 1.f);  // The last real step of the first episode.
  EXPECT_EQ(b.terminal.sum(), 1.f);
  // Episode 0's final state sits at t = 4, the padding after it is zero.
  const sim::TaskSpec& s = spec;
  for (int k = 0; k < s.state_dim; ++k) EXPECT_EQ(b.states(4, k), episodes[0].next_state(k));
  EXPECT_TRUE(b.states.row(5).isZero());
  EXPECT_TRUE(b.states.row(6).isZero());
  EXPECT_EQ(b.rewards(0), episodes[0].team_rewards(0));
  EXPECT_EQ(b.rewards(6), episodes[1].team_rewards(0));
}

TEST(EpisodeBatchTest, BadEpisodesAreClearErrors) {
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  auto nan = RandomEpisodes(proto::NAVIGATION, 1, 2);
  nan[0].set_observations(7, std::nanf(""));
  EXPECT_THROW(BatchFromEpisodes(nan, spec), Error);
  auto foreign = RandomEpisodes(proto::PREDATOR_PREY, 1, 2);
  try {
    BatchFromEpisodes(foreign, spec);
    ADD_FAILURE() << "a predator-prey episode went into a navigation batch";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("another task"), std::string::npos) << e.what();
  }
  auto cut = RandomEpisodes(proto::NAVIGATION, 1, 2);
  cut[0].clear_next_observations();
  EXPECT_THROW(BatchFromEpisodes(cut, spec), Error);
}

TEST(EpisodeBatchTest, TheCopyUnderGThenGInverseIsTheBatch) {
  for (proto::Task task : {proto::NAVIGATION, proto::PREDATOR_PREY, proto::FORMATION_CHANGE}) {
    sim::EnvOptions options;
    options.discrete_wheels = true;
    const sim::TaskSpec spec = sim::MakeTask(task, options)->spec();
    const EpisodeBatch b = BatchFromEpisodes(RandomEpisodes(task, 2, 5, 6), spec);
    for (const symmetry::GroupElement& g : symmetry::NonIdentityElements(true, 1)) {
      const EpisodeBatch back = TransformEpisodes(spec, g.Inverse(), TransformEpisodes(spec, g, b));
      EXPECT_TRUE(back.obs.isApprox(b.obs, 1e-5f)) << spec.name << " " << g.Label();
      EXPECT_TRUE(back.states.isApprox(b.states, 1e-5f)) << spec.name << " " << g.Label();
      EXPECT_EQ(back.actions, b.actions) << spec.name << " " << g.Label();
      EXPECT_EQ(back.rewards, b.rewards);
    }
  }
}

TEST(OffPolicyTermsTest, DoubleQTakesTheTargetsValueOfTheOnlineArgmax) {
  const torch::Tensor online = torch::tensor({0.f, 3.f, 1.f, 5.f, 0.f, 0.f}).view({2, 3});
  const torch::Tensor target = torch::tensor({10.f, 20.f, 30.f, 40.f, 50.f, 60.f}).view({2, 3});
  const torch::Tensor v = DoubleQ(online, target);
  EXPECT_FLOAT_EQ(v[0].item<float>(), 20.f);  // Online argmax 1, not the target's own argmax 2.
  EXPECT_FLOAT_EQ(v[1].item<float>(), 40.f);
}

TEST(OffPolicyTermsTest, TargetsBootstrapAtTheTimeLimitButNotAfterATerminalAndPaddingCountsForNothing) {
  const torch::Tensor y = TdTargets(torch::tensor({1.f, 1.f}), torch::tensor({0.f, 1.f}), torch::tensor({10.f, 10.f}), 0.5);
  EXPECT_FLOAT_EQ(y[0].item<float>(), 6.f);
  EXPECT_FLOAT_EQ(y[1].item<float>(), 1.f);
  // Two real steps with errors 1 and 3, one padded step with a huge error.
  const torch::Tensor loss = MaskedMeanSquare(torch::tensor({1.f, 3.f, 1000.f}), torch::tensor({1.f, 1.f, 0.f}));
  EXPECT_FLOAT_EQ(loss.item<float>(), 5.f);
}

TEST(OffPolicyTermsTest, PolyakMovesTargetsByTau) {
  torch::nn::Linear source(2, 1), target(2, 1);
  {
    torch::NoGradGuard no_grad;
    source->weight.fill_(1.f);
    source->bias.fill_(1.f);
    target->weight.fill_(0.f);
    target->bias.fill_(0.f);
  }
  PolyakUpdate(*source, *target, 0.25);
  EXPECT_FLOAT_EQ(target->weight[0][0].item<float>(), 0.25f);
  PolyakUpdate(*source, *target, 0.25);
  EXPECT_FLOAT_EQ(target->bias[0].item<float>(), 0.25f + 0.25f * 0.75f);
  HardUpdate(*source, *target);
  EXPECT_FLOAT_EQ(target->weight[0][1].item<float>(), 1.f);
}

TEST(OffPolicyTermsTest, RewardScalerMatchesTheStatisticsOfEverythingObserved) {
  RewardScaler scaler;
  const torch::Tensor first = torch::tensor({-8.f, -6.f, -10.f}), second = torch::tensor({-2.f, -4.f});
  scaler->Observe(first);
  scaler->Observe(second);
  const torch::Tensor all = torch::cat({first, second}).to(torch::kFloat64);
  const double mean = all.mean().item<double>(), sd = all.var(/*unbiased=*/false).sqrt().item<double>();
  EXPECT_NEAR(scaler->Standardise(torch::tensor({-6.f})).item<float>(), (-6.0 - mean) / sd, 1e-5);
  EXPECT_NEAR(scaler->Standardise(torch::tensor({0.f})).item<float>(), (0.0 - mean) / sd, 1e-5);
  // Buffers: a copy loaded from the archive standardises alike.
  RewardScaler restored;
  LoadTrainState(SaveTrainState({{"s", scaler.ptr().get(), nullptr}}), {{"s", restored.ptr().get(), nullptr}}, "scaler");
  EXPECT_FLOAT_EQ(restored->Standardise(torch::tensor({1.f})).item<float>(),
                  scaler->Standardise(torch::tensor({1.f})).item<float>());
}

TEST(QMixerTest, JointValueIsMonotonicInEveryAgentsQ) {
  torch::manual_seed(7);
  nn::QMixer mixer(3, 10, 8, 16);
  const torch::Tensor q = torch::randn({256, 3}).requires_grad_(true);
  const torch::Tensor s = torch::randn({256, 10}) * 3;
  mixer(q, s).sum().backward();
  EXPECT_GE(q.grad().min().item<float>(), 0.f);  // ∂Q_tot/∂Q_i ≥ 0 on every row.
  EXPECT_GT(q.grad().max().item<float>(), 0.f);
}

TEST(QValueConsistencyTest, ZeroForAnEquivariantQAndPositiveOtherwise) {
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  const symmetry::GroupElement g = symmetry::NonIdentityElements(true, 1).at(0);  // rot90.
  const auto map = DiscreteActionMap(spec, g);
  torch::manual_seed(2);
  const torch::Tensor q = torch::randn({8, 5});
  // Q at g·o equal to Q at o with its actions carried through g: equivariant.
  EXPECT_LT(QValueConsistency(CarryActionColumns(q, map), q, map).item<float>(), 1e-10);
  EXPECT_GT(QValueConsistency(q, q, map).item<float>(), 1e-2);  // The same Q in both frames is not.
  const torch::Tensor mu = torch::randn({8, 2});
  EXPECT_FLOAT_EQ(ActionConsistency(mu, mu).item<float>(), 0.f);
  EXPECT_NEAR(ActionConsistency(mu + 1.f, mu).item<float>(), 2.f, 1e-5);
}

TEST(QmixLearnerTest, UpdatesReduceTheTdErrorOnAFixedBatch) {
  const proto::ExperimentConfig config = QmixConfig();
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  auto learner = MakeOffPolicyLearner(config, spec);
  const EpisodeBatch b = BatchFromEpisodes(RandomEpisodes(proto::NAVIGATION, 8, 4), spec);
  std::mt19937_64 rng(1);
  const double first = learner->Update(b, {}, rng).td_loss;
  double last = first;
  for (int k = 0; k < 60; ++k) last = learner->Update(b, {}, rng).td_loss;
  EXPECT_LT(last, 0.5 * first);
  EXPECT_EQ(learner->updates(), 61u);
}

TEST(QmixLearnerTest, ForcedAugmentationTrainsOnBothHalvesAndTheConsistencyTermIsReported) {
  const proto::ExperimentConfig config = QmixConfig(proto::SE);
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  auto learner = MakeOffPolicyLearner(config, spec);
  const EpisodeBatch b = BatchFromEpisodes(RandomEpisodes(proto::NAVIGATION, 4, 4), spec);
  std::mt19937_64 rng(1);
  const OffPolicyStats plain = learner->Update(b, symmetry::Lambdas::Same(0.0, 0.0), rng);
  EXPECT_FALSE(plain.augmented);
  EXPECT_EQ(plain.samples, 4 * 25);
  EXPECT_EQ(plain.consistency_agent, 0.0);
  learner->set_forced_augmentation(2);
  const OffPolicyStats aug = learner->Update(b, symmetry::Lambdas::Same(0.0, 0.5), rng);
  EXPECT_TRUE(aug.augmented);
  EXPECT_EQ(aug.augment_element, 2);
  EXPECT_EQ(aug.samples, 2 * 4 * 25);
  EXPECT_GT(aug.consistency_agent, 0.0);  // An untrained network is not equivariant.
  EXPECT_GT(aug.consistency_joint, 0.0);
}

TEST(QmixLearnerTest, CheckpointRoundTripContinuesIdentically) {
  const proto::ExperimentConfig config = QmixConfig(proto::SE);
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  const EpisodeBatch b = BatchFromEpisodes(RandomEpisodes(proto::NAVIGATION, 4, 6), spec);
  auto a = MakeOffPolicyLearner(config, spec);
  std::mt19937_64 rng(1);
  for (int k = 0; k < 3; ++k) a->Update(b, symmetry::Lambdas::Same(0.5, 0.5), rng);
  proto::Checkpoint c;
  a->Save(&c);
  auto restored = MakeOffPolicyLearner(QmixConfig(proto::SE), spec);
  restored->Load(c);
  std::mt19937_64 rng_a(9), rng_b(9);
  const double loss_a = a->Update(b, symmetry::Lambdas::Same(0.5, 0.5), rng_a).td_loss;
  const double loss_b = restored->Update(b, symmetry::Lambdas::Same(0.5, 0.5), rng_b).td_loss;
  EXPECT_DOUBLE_EQ(loss_a, loss_b);
  EXPECT_EQ(a->Snapshot().SerializeAsString(), restored->Snapshot().SerializeAsString());
  // The actors' Eigen path reads the agent network from the snapshot.
  const nn::EigenPolicy policy = nn::EigenPolicy::FromSnapshot(a->Snapshot());
  EXPECT_EQ(policy.Forward(Eigen::MatrixXf::Zero(3, spec.obs_dim)).cols(), 5);
}

TEST(QmixLearnerTest, ContinuousActionsAreRefusedClearly) {
  proto::ExperimentConfig config = QmixConfig();
  config.set_task(proto::FORMATION_CHANGE);
  const sim::TaskSpec spec = sim::MakeTask(proto::FORMATION_CHANGE)->spec();  // Wheel speeds, not discretised.
  EXPECT_THROW(MakeOffPolicyLearner(config, spec), Error);
}

}  // namespace
}  // namespace pse::learner

namespace pse::learner {
namespace {

proto::ExperimentConfig MaddpgConfig(proto::Task task, proto::Variant variant = proto::BASELINE) {
  proto::ExperimentConfig c;
  c.set_task(task);
  c.set_algorithm(proto::MADDPG);
  c.set_variant(variant);
  c.set_seed(4);
  c.mutable_off_policy()->add_hidden_sizes(32);
  return c;
}

TEST(OffPolicyTermsTest, StraightThroughGumbelIsOneHotForwardAndPassesGradients) {
  torch::manual_seed(3);
  const torch::Tensor logits = torch::randn({64, 5}).requires_grad_(true);
  const torch::Tensor y = StraightThroughGumbel(logits);
  EXPECT_TRUE(torch::allclose(y.sum(1), torch::ones({64})));
  EXPECT_EQ((y == 1).sum().item<int64_t>(), 64);  // One-hot rows.
  (y * torch::arange(5).to(torch::kFloat32)).sum().backward();
  EXPECT_GT(logits.grad().abs().sum().item<float>(), 0.f);  // The relaxed sample's gradient reaches the logits.
  // Samples follow softmax(logits): a logit 3 above the others wins ≈ e³/(e³ + 4) of the time.
  const torch::Tensor skewed = torch::tensor({3.f, 0.f, 0.f, 0.f, 0.f}).repeat({4000, 1});
  const double wins = StraightThroughGumbel(skewed).select(1, 0).mean().item<double>();
  EXPECT_NEAR(wins, std::exp(3.0) / (std::exp(3.0) + 4.0), 0.03);
}

TEST(MaddpgLearnerTest, DiscreteUpdatesTrainActorAndCriticAndRoundTripThroughACheckpoint) {
  const proto::ExperimentConfig config = MaddpgConfig(proto::NAVIGATION, proto::SE);
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  const EpisodeBatch b = BatchFromEpisodes(RandomEpisodes(proto::NAVIGATION, 4, 8), spec);
  auto a = MakeOffPolicyLearner(config, spec);
  const std::string before = a->Snapshot().SerializeAsString();
  std::mt19937_64 rng(1);
  const double first = a->Update(b, {}, rng).td_loss;
  double last = first;
  for (int k = 0; k < 40; ++k) last = a->Update(b, {}, rng).td_loss;
  EXPECT_LT(last, first);
  EXPECT_NE(a->Snapshot().SerializeAsString(), before);
  a->set_forced_augmentation(1);
  const OffPolicyStats aug = a->Update(b, symmetry::Lambdas::Same(0.0, 0.5), rng);
  EXPECT_TRUE(aug.augmented);
  EXPECT_EQ(aug.samples, 2 * 4 * 25);
  EXPECT_GT(aug.consistency_agent, 0.0);
  EXPECT_GT(aug.consistency_joint, 0.0);
  a->set_forced_augmentation(0);
  proto::Checkpoint c;
  a->Save(&c);
  auto restored = MakeOffPolicyLearner(config, spec);
  restored->Load(c);
  EXPECT_EQ(a->Snapshot().SerializeAsString(), restored->Snapshot().SerializeAsString());
  torch::manual_seed(11);  // The Gumbel draws come from LibTorch's generator.
  std::mt19937_64 rng_a(5), rng_b(5);
  const double loss_a = a->Update(b, {}, rng_a).td_loss;
  torch::manual_seed(11);
  const double loss_b = restored->Update(b, {}, rng_b).td_loss;
  EXPECT_DOUBLE_EQ(loss_a, loss_b);
}

TEST(MaddpgLearnerTest, TheMeasuredVariantsTrainToo) {
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  const EpisodeBatch b = BatchFromEpisodes(RandomEpisodes(proto::NAVIGATION, 4, 8), spec);
  for (int variant = 0; variant < 4; ++variant) {
    proto::ExperimentConfig config = MaddpgConfig(proto::NAVIGATION);
    config.mutable_off_policy()->set_standardise_rewards(variant == 3);
    config.mutable_off_policy()->set_maddpg_expected_q(variant == 0);
    config.mutable_off_policy()->set_maddpg_policy_partners(variant == 1);
    config.mutable_off_policy()->set_maddpg_greedy_targets(variant == 2);
    auto learner = MakeOffPolicyLearner(config, spec);
    const std::string before = learner->Snapshot().SerializeAsString();
    std::mt19937_64 rng(1);
    for (int k = 0; k < 5; ++k) EXPECT_TRUE(std::isfinite(learner->Update(b, {}, rng).actor_loss)) << variant;
    EXPECT_NE(learner->Snapshot().SerializeAsString(), before) << variant;
  }
}

TEST(MaddpgLearnerTest, ContinuousActorsAreSquashedAndCarryTheirExplorationNoise) {
  proto::ExperimentConfig config = MaddpgConfig(proto::FORMATION_CHANGE, proto::PSE);
  config.mutable_symmetry()->set_group(proto::SymmetryConfig::D4);
  config.mutable_off_policy()->set_exploration_noise(0.2);
  const sim::TaskSpec spec = sim::MakeTask(proto::FORMATION_CHANGE)->spec();
  auto learner = MakeOffPolicyLearner(config, spec);
  const nn::EigenPolicy policy = nn::EigenPolicy::FromSnapshot(learner->Snapshot());
  EXPECT_TRUE(policy.spec().squash_means());
  const Eigen::MatrixXf means = policy.Forward(Eigen::MatrixXf::Random(8, spec.obs_dim) * 100);
  EXPECT_LE(means.cwiseAbs().maxCoeff(), 1.f);
  std::mt19937_64 rng(2);
  const Eigen::MatrixXf obs = Eigen::MatrixXf::Zero(2000, spec.obs_dim);
  const Eigen::MatrixXf noisy = policy.Act(obs, rng).actions - policy.Forward(obs);
  const float sd = std::sqrt(noisy.col(0).array().square().mean());
  EXPECT_NEAR(sd, 0.2f, 0.02f);
  const EpisodeBatch b = BatchFromEpisodes(RandomEpisodes(proto::FORMATION_CHANGE, 2, 9, 6, /*discrete_wheels=*/false), spec);
  std::mt19937_64 update_rng(1);
  learner->set_forced_augmentation(4);  // A reflection: the wheels swap.
  const OffPolicyStats s = learner->Update(b, symmetry::Lambdas::Same(1.0, 1.0), update_rng);
  EXPECT_TRUE(std::isfinite(s.td_loss));
  EXPECT_GT(s.consistency_agent, 0.0);
}

}  // namespace
}  // namespace pse::learner
