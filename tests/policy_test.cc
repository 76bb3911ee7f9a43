// Eigen inference against LibTorch, snapshots, and learner checkpoints.
#include <gtest/gtest.h>
#include <torch/script.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.h"
#include "learner/mappo/mappo.h"
#include "learner/pse/augment.h"
#include "rollout/rollout.h"
#include "nn/eigen_policy.h"
#include "nn/eigen_log_softmax.h"
#include "nn/eigen_tanh.h"
#include "nn/model_spec.h"
#include "nn/networks.h"
#include "nn/torchscript_export.h"
#include "sim/make_env.h"

namespace pse {
namespace {

// A navigation MAPPO config with `epochs` PPO epochs (0: the default).
proto::ExperimentConfig NavigationMappo(uint32_t epochs) {
  proto::ExperimentConfig config;
  config.set_task(proto::NAVIGATION);
  config.set_algorithm(proto::MAPPO);
  if (epochs > 0) config.mutable_mappo()->set_ppo_epochs(epochs);
  return config;
}

// NavigationMappo(1) with one minibatch and PSE's copies in place over D4.
proto::ExperimentConfig InPlaceNavigationMappo() {
  proto::ExperimentConfig config = NavigationMappo(1);
  config.mutable_mappo()->set_num_minibatches(1);
  config.set_variant(proto::PSE);
  config.mutable_symmetry()->set_group(proto::SymmetryConfig::D4);
  config.mutable_symmetry()->set_augment(proto::SymmetryConfig::IN_PLACE);
  return config;
}

proto::ModelSpec Spec(bool discrete, bool feature_norm) {
  return nn::MlpSpec(14, 18, discrete ? 5 : 2, discrete, {64, 32}, feature_norm);
}

// λ per D4 element with only flip (index 3) in C1: λ1 = 1, λ2 = `loss`.
symmetry::Lambdas FlipOnly(double loss) {
  symmetry::Lambdas l = symmetry::Lambdas::Same(1.0 / 7, loss / 7);
  l.element_augment = {0, 0, 0, 1, 0, 0, 0};
  l.element_loss = {0, 0, 0, loss, 0, 0, 0};
  return l;
}

// Non-trivial weights everywhere (LayerNorm gains and biases included).
void Randomize(nn::Actor& actor, nn::Critic& critic) {
  torch::NoGradGuard no_grad;
  for (auto& p : actor->parameters()) p.copy_(torch::randn_like(p) * 0.5);
  for (auto& p : critic->parameters()) p.copy_(torch::randn_like(p) * 0.5);
}

// A snapshot of randomised networks, as a learner would publish it.
proto::WeightsSnapshot RandomSnapshot(bool discrete, bool feature_norm) {
  const proto::ModelSpec spec = Spec(discrete, feature_norm);
  nn::Actor actor(spec);
  nn::Critic critic(spec);
  Randomize(actor, critic);
  return nn::ToSnapshot(actor, critic, spec);
}

// The trunks' tanh (nn/eigen_tanh.h): LibTorch's values within Eigen's
// approximation error, saturating at ±1, and tanh's own gradient.
// Vectorised over the rows, LayerNormRows still computes each row's
// definition bit for bit: the actors' and pse train's actions do not move.
TEST(LayerNormRowsTest, IsEachRowsLayerNormBitForBit) {
  for (const auto& [rows, cols] : {std::pair{1, 14}, std::pair{7, 18}, std::pair{384, 64}, std::pair{33, 128}}) {
    const Eigen::MatrixXf input = Eigen::MatrixXf::Random(rows, cols) * 3.0f;
    const Eigen::RowVectorXf gain = Eigen::RowVectorXf::Random(cols), bias = Eigen::RowVectorXf::Random(cols);
    Eigen::MatrixXf fast = input;
    nn::LayerNormRows(&fast, gain, bias);
    for (int r = 0; r < rows; ++r) {
      const Eigen::RowVectorXf row = input.row(r);
      float mean = row(0), var = 0;
      for (int c = 1; c < cols; ++c) mean += row(c);
      mean /= static_cast<float>(cols);
      for (int c = 0; c < cols; ++c) var += (row(c) - mean) * (row(c) - mean);
      const float sd = std::sqrt(var / static_cast<float>(cols) + 1e-5f);
      for (int c = 0; c < cols; ++c) {
        ASSERT_EQ(fast(r, c), (row(c) - mean) / sd * gain(c) + bias(c)) << rows << "x" << cols << " at " << r << "," << c;
      }
    }
  }
  Eigen::MatrixXf no_columns(3, 0);
  nn::LayerNormRows(&no_columns, Eigen::RowVectorXf(0), Eigen::RowVectorXf(0));  // Nothing to do, nothing read.
  EXPECT_EQ(no_columns.rows(), 3);
}

TEST(EigenTanhTest, MatchesTorchTanhAndItsGradient) {
  torch::Tensor x = torch::cat({torch::linspace(-20, 20, 4001), torch::randn({997}) * 3}).set_requires_grad(true);
  const torch::Tensor y = nn::EigenTanh(x);
  const torch::Tensor expected = torch::tanh(x.detach());
  EXPECT_LE((y.detach() - expected).abs().max().item<float>(), 1e-6f);
  EXPECT_EQ(y.detach().max().item<float>(), 1.0f);
  EXPECT_EQ(y.detach().min().item<float>(), -1.0f);
  const torch::Tensor weights = torch::randn({x.size(0)});
  (y * weights).sum().backward();
  const torch::Tensor expected_grad = weights * (1 - expected * expected);
  EXPECT_LE((x.grad() - expected_grad).abs().max().item<float>(), 1e-5f);
  // Not contiguous, or not float: LibTorch's own tanh, the same values.
  const torch::Tensor wide = torch::randn({8, 6});
  const torch::Tensor strided = wide.t();
  EXPECT_TRUE(torch::equal(nn::EigenTanh(strided), torch::tanh(strided)));
  const torch::Tensor doubles = wide.to(torch::kFloat64);
  EXPECT_TRUE(torch::equal(nn::EigenTanh(doubles), torch::tanh(doubles)));
}

// The categorical terms' log_softmax (nn/eigen_log_softmax.h): LibTorch's
// values and gradient on 5 actions (navigation's) and 64, with logits large
// enough that an unshifted exp would overflow.
TEST(EigenLogSoftmaxTest, MatchesTorchLogSoftmaxAndItsGradient) {
  torch::manual_seed(12);
  for (int64_t actions : {5, 64}) {
    torch::Tensor logits = torch::randn({300, actions}) * 4;
    logits[0][0] = 200.0f;  // exp(200) overflows float.
    const torch::Tensor upstream = torch::randn({300, actions});
    auto run = [&](bool eigen) {
      const torch::Tensor x = logits.clone().set_requires_grad(true);
      const torch::Tensor y = eigen ? nn::EigenLogSoftmax(x) : torch::log_softmax(x, -1);
      (y * upstream).sum().backward();
      return std::make_pair(y.detach(), x.grad());
    };
    const auto [y, dx] = run(true);
    const auto [expected_y, expected_dx] = run(false);
    EXPECT_TRUE(torch::isfinite(y).all().item<bool>());
    EXPECT_LE((y - expected_y).abs().max().item<float>(), 1e-5f) << actions << " actions";
    EXPECT_LE((dx - expected_dx).abs().max().item<float>(), 1e-5f) << actions << " actions";
  }
  // A 1-D tensor is not the Eigen path's: LibTorch's own, the same values.
  const torch::Tensor flat = torch::randn({7});
  EXPECT_TRUE(torch::equal(nn::EigenLogSoftmax(flat), torch::log_softmax(flat, -1)));
}

TEST(EigenPolicyTest, MatchesLibTorchOnRandomWeightsAndInputs) {
  torch::manual_seed(4);
  for (bool discrete : {true, false}) {
    for (bool norm : {true, false}) {
      const proto::ModelSpec spec = Spec(discrete, norm);
      nn::Actor actor(spec);
      nn::Critic critic(spec);
      Randomize(actor, critic);
      const nn::EigenPolicy eigen = nn::EigenPolicy::FromSnapshot(nn::ToSnapshot(actor, critic, spec));
      const torch::Tensor obs = torch::randn({32, 14}) * 3;
      const torch::Tensor expected = actor(obs).detach().contiguous();
      Eigen::MatrixXf in(32, 14);
      for (int r = 0; r < 32; ++r)
        for (int c = 0; c < 14; ++c) in(r, c) = obs[r][c].item<float>();
      const Eigen::MatrixXf got = eigen.Forward(in);
      ASSERT_EQ(got.cols(), expected.size(1));
      float worst = 0;
      for (int r = 0; r < 32; ++r)
        for (int c = 0; c < got.cols(); ++c) worst = std::max(worst, std::abs(got(r, c) - expected[r][c].item<float>()));
      EXPECT_LE(worst, 1e-5f) << "discrete " << discrete << " feature_norm " << norm;
    }
  }
}

TEST(EigenPolicyTest, SampledLogProbsAreTheDistributionsOwn) {
  torch::manual_seed(5);
  const proto::ModelSpec spec = Spec(true, true);
  nn::Actor actor(spec);
  nn::Critic critic(spec);
  Randomize(actor, critic);
  const nn::EigenPolicy eigen = nn::EigenPolicy::FromSnapshot(nn::ToSnapshot(actor, critic, spec));
  const Eigen::MatrixXf obs = Eigen::MatrixXf::Random(8, 14);
  std::mt19937_64 rng(1);
  const nn::ActResult act = eigen.Act(obs, rng);
  const Eigen::MatrixXf logits = eigen.Forward(obs);
  for (int r = 0; r < 8; ++r) {
    const int a = static_cast<int>(act.actions(r, 0));
    ASSERT_GE(a, 0);
    ASSERT_LT(a, 5);
    const float lse = std::log((logits.row(r).array() - logits.row(r).maxCoeff()).exp().sum()) + logits.row(r).maxCoeff();
    EXPECT_NEAR(act.log_probs(r), logits(r, a) - lse, 1e-5);
  }
}

TEST(EigenPolicyTest, MissingOrMisshapenTensorsAreClearErrors) {
  const proto::ModelSpec spec = Spec(true, false);
  nn::Actor actor(spec);
  nn::Critic critic(spec);
  proto::WeightsSnapshot s = nn::ToSnapshot(actor, critic, spec);
  proto::WeightsSnapshot missing = s;
  missing.mutable_tensors()->RemoveLast();
  for (auto& t : *missing.mutable_tensors()) {
    if (t.name() == "actor.head.bias") t.set_name("actor.head.bias_renamed");
  }
  EXPECT_THROW(nn::EigenPolicy::FromSnapshot(missing), Error);
  proto::WeightsSnapshot wrong = s;
  wrong.mutable_tensors(0)->add_shape(2);
  EXPECT_THROW(nn::EigenPolicy::FromSnapshot(wrong), Error);
  EXPECT_THROW(nn::LoadSnapshot(wrong, actor, critic), Error);
  const nn::EigenPolicy ok = nn::EigenPolicy::FromSnapshot(s);
  EXPECT_THROW(ok.Forward(Eigen::MatrixXf::Zero(2, 13)), Error);  // Wrong observation width.
  // A layer of no units (its empty tensors would fit their shapes) is refused
  // by name before anything is read.
  proto::WeightsSnapshot hollow = s;
  hollow.mutable_spec()->set_hidden_sizes(0, 0);
  try {
    nn::EigenPolicy::FromSnapshot(hollow);
    ADD_FAILURE() << "a hidden layer of 0 units was loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hidden layer 0 has no units"), std::string::npos) << e.what();
  }
}

// Weights that would act NaN (every environment refuses such an action and
// the actor would stop): refused at loading, naming the tensor.
TEST(EigenPolicyTest, NonFiniteTensorsAndADivergedLogStdAreClearErrors) {
  const proto::ModelSpec spec = Spec(/*discrete=*/false, false);
  nn::Actor actor(spec);
  nn::Critic critic(spec);
  const proto::WeightsSnapshot s = nn::ToSnapshot(actor, critic, spec);
  auto tensor = [](proto::WeightsSnapshot& w, const std::string& name) -> proto::NamedTensor& {
    for (auto& t : *w.mutable_tensors()) {
      if (t.name() == name) return t;
    }
    throw std::runtime_error("no tensor " + name);
  };
  auto error = [](const proto::WeightsSnapshot& w) -> std::string {
    try {
      nn::EigenPolicy::FromSnapshot(w);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  proto::WeightsSnapshot nan = s;
  tensor(nan, "actor.fc0.weight").set_data(3, std::nanf(""));
  EXPECT_EQ(error(nan), "weights: tensor 'actor.fc0.weight' holds NaN or infinite values");
  proto::WeightsSnapshot inf = s;
  tensor(inf, "actor.head.bias").set_data(0, INFINITY);
  EXPECT_EQ(error(inf), "weights: tensor 'actor.head.bias' holds NaN or infinite values");
  proto::WeightsSnapshot diverged = s;
  tensor(diverged, "actor.log_std").set_data(0, 21.f);
  EXPECT_NE(error(diverged).find("actor.log_std reaches 21"), std::string::npos) << error(diverged);
  tensor(diverged, "actor.log_std").set_data(0, nn::EigenPolicy::kMaxLogStd);
  EXPECT_EQ(error(diverged), "") << "at the bound: a policy still";
}

// The exported module is the Eigen path, loaded by plain LibTorch.
TEST(TorchScriptExportTest, LoadedModuleMatchesTheEigenPolicyAndCarriesTheSpec) {
  torch::manual_seed(5);
  for (bool discrete : {true, false}) {
    for (bool norm : {true, false}) {
      proto::WeightsSnapshot snapshot = RandomSnapshot(discrete, norm);
      snapshot.set_version(42);
      const std::string path = ::testing::TempDir() + "/policy-" + std::to_string(discrete) + std::to_string(norm) + ".pt";
      nn::ExportTorchScript(snapshot, path);
      torch::jit::ExtraFilesMap extra{{"pse_spec.txt", ""}};
      torch::jit::Module module = torch::jit::load(path, c10::nullopt, extra);
      EXPECT_NE(extra["pse_spec.txt"].find("version: 42"), std::string::npos) << extra["pse_spec.txt"];
      const nn::EigenPolicy eigen = nn::EigenPolicy::FromSnapshot(snapshot);
      Eigen::MatrixXf in = Eigen::MatrixXf::Random(16, 14) * 3;
      const Eigen::MatrixXf expected = eigen.Forward(in);
      torch::Tensor obs = torch::empty({16, 14});
      for (int r = 0; r < 16; ++r)
        for (int c = 0; c < 14; ++c) obs[r][c] = in(r, c);
      const torch::Tensor got = module.forward({obs}).toTensor();
      ASSERT_EQ(got.size(0), 16);
      ASSERT_EQ(got.size(1), expected.cols());
      float worst = 0;
      for (int r = 0; r < 16; ++r)
        for (int c = 0; c < expected.cols(); ++c) worst = std::max(worst, std::abs(got[r][c].item<float>() - expected(r, c)));
      EXPECT_LE(worst, 1e-5f) << "discrete " << discrete << " feature_norm " << norm;
      const torch::Tensor action = module.get_method("act")({obs[3]}).toTensor();  // One robot's observation.
      std::mt19937_64 rng(1);
      const Eigen::MatrixXf mode = eigen.Act(in.row(3), rng, /*deterministic=*/true).actions;
      if (discrete) {
        EXPECT_EQ(action.item<int64_t>(), static_cast<int64_t>(mode(0, 0)));
      } else {
        ASSERT_EQ(action.numel(), mode.cols());
        for (int c = 0; c < mode.cols(); ++c) EXPECT_NEAR(action[c].item<float>(), mode(0, c), 1e-5f);
      }
    }
  }
}

TEST(TorchScriptExportTest, MalformedSnapshotIsAClearError) {
  proto::WeightsSnapshot snapshot = RandomSnapshot(true, true);
  for (auto& t : *snapshot.mutable_tensors()) {
    if (t.name() == "actor.head.weight") t.mutable_data()->RemoveLast();
  }
  try {
    nn::ExportTorchScript(snapshot, ::testing::TempDir() + "/bad.pt");
    FAIL() << "exported a malformed snapshot";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("actor.head.weight"), std::string::npos) << e.what();
  }
}

// The collector acts on every environment in one forward per step. Replaying
// the same environments one at a time, each with its own Act call on a copy
// of the random stream, must give the same observations, actions and
// rewards: rows are sampled in (env, agent) order and each env steps with
// its own rows.
TEST(RolloutCollectorTest, OneForwardForAllEnvsMatchesActingOneEnvAtATime) {
  constexpr int kEnvs = 3, kSteps = 6;
  constexpr uint64_t kSeed = 11;
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, kEnvs, kSeed);
  const proto::ExperimentConfig config = NavigationMappo(0);
  learner::MappoLearner learner(config, collector.spec());
  const nn::EigenPolicy policy = nn::EigenPolicy::FromSnapshot(learner.Snapshot());
  std::mt19937_64 rng(5);
  std::mt19937_64 replay_rng = rng;
  rollout::EpisodeStats stats;
  const rollout::RolloutBatch b = collector.Collect(policy, kSteps, rng, &stats);

  const int N = collector.spec().num_agents;
  auto task = sim::MakeTask(proto::NAVIGATION, sim::EnvOptions{});
  std::vector<std::unique_ptr<sim::Env>> envs;
  for (int e = 0; e < kEnvs; ++e) {
    envs.push_back(std::make_unique<sim::Env>(task, sim::EnvOptions{}));
    envs.back()->Reset(kSeed + static_cast<uint64_t>(e));  // The collector's first-episode seed.
  }
  Eigen::MatrixXf obs;
  for (int t = 0; t < kSteps; ++t) {
    for (int e = 0; e < kEnvs; ++e) {
      const int row = (t * kEnvs + e) * N;
      envs[static_cast<size_t>(e)]->Observe(&obs);
      ASSERT_TRUE(obs == b.obs.middleRows(row, N)) << "step " << t << " env " << e;
      const nn::ActResult act = policy.Act(obs, replay_rng);
      ASSERT_TRUE(act.actions == b.actions.middleRows(row, N)) << "step " << t << " env " << e;
      EXPECT_LT((act.log_probs - b.log_probs.segment(row, N)).cwiseAbs().maxCoeff(), 1e-5f);
      const sim::StepResult r = envs[static_cast<size_t>(e)]->Step(act.actions);
      ASSERT_FALSE(r.done);  // Navigation episodes outlast kSteps: no resets to replay.
      EXPECT_TRUE(r.rewards == b.rewards.segment(row, N)) << "step " << t << " env " << e;
    }
  }
  EXPECT_EQ(stats.steps, kSteps * kEnvs);
}

// Two lanes step the first half of the environments on a thread of their
// own: the batch, the episodes' order and the next rollout's starting states
// are those of one lane, across episode ends and resets, with an odd count.
TEST(RolloutCollectorTest, TwoLanesCollectWhatOneLaneCollects) {
  constexpr int kEnvs = 3, kSteps = 60;  // Navigation's episodes last 25 steps.
  const proto::ExperimentConfig config = NavigationMappo(0);
  rollout::RolloutCollector one(proto::NAVIGATION, sim::EnvOptions{}, kEnvs, 11), two(proto::NAVIGATION, sim::EnvOptions{}, kEnvs, 11);
  two.set_two_lanes(true);
  learner::MappoLearner learner(config, one.spec());
  const nn::EigenPolicy policy = nn::EigenPolicy::FromSnapshot(learner.Snapshot());
  for (int round = 0; round < 2; ++round) {
    std::mt19937_64 rng_one(5 + round), rng_two(5 + round);
    rollout::EpisodeStats stats_one, stats_two;
    const rollout::RolloutBatch a = one.Collect(policy, kSteps, rng_one, &stats_one);
    const rollout::RolloutBatch b = two.Collect(policy, kSteps, rng_two, &stats_two);
    EXPECT_TRUE(a.obs == b.obs && a.states == b.states && a.actions == b.actions) << "round " << round;
    EXPECT_TRUE(a.rewards == b.rewards && a.dones == b.dones && a.next_states == b.next_states) << "round " << round;
    EXPECT_GT(a.dones.sum(), 0) << "episodes must end within the round";
    EXPECT_EQ(stats_one.returns, stats_two.returns);
    EXPECT_EQ(stats_one.steps, stats_two.steps);
  }
  // Demonstrations (formation change, Bullet) too.
  rollout::RolloutCollector fc_one(proto::FORMATION_CHANGE, sim::EnvOptions{}, kEnvs, 7), fc_two(proto::FORMATION_CHANGE, sim::EnvOptions{}, kEnvs, 7);
  fc_two.set_two_lanes(true);
  rollout::EpisodeStats s1, s2;
  const rollout::RolloutBatch d1 = fc_one.CollectDemonstration(10, &s1), d2 = fc_two.CollectDemonstration(10, &s2);
  EXPECT_TRUE(d1.obs == d2.obs && d1.actions == d2.actions && d1.rewards == d2.rewards);
}

TEST(MappoLearnerTest, CheckpointRoundTripContinuesIdentically) {
  proto::ExperimentConfig config = NavigationMappo(2);
  config.mutable_mappo()->add_hidden_sizes(16);
  config.mutable_mappo()->set_use_reward_norm(true);  // Its state must round-trip too.
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 2, 3);
  learner::MappoLearner a(config, collector.spec());
  std::mt19937_64 rng(9);
  symmetry::Lambdas lambdas = symmetry::Lambdas::Same(0.7, 0.5);
  rollout::EpisodeStats stats;
  for (int i = 0; i < 2; ++i) {
    const auto batch = collector.Collect(nn::EigenPolicy::FromSnapshot(a.Snapshot()), 25, rng, &stats);
    a.Update(batch, lambdas, rng);
  }
  proto::Checkpoint c;
  a.Save(&c);
  config.set_seed(1234);  // Different initial weights: the checkpoint must overwrite them.
  learner::MappoLearner b(config, collector.spec());
  b.Load(c);
  EXPECT_EQ(b.iteration(), 2u);
  const auto batch = collector.Collect(nn::EigenPolicy::FromSnapshot(a.Snapshot()), 25, rng, &stats);
  std::mt19937_64 rng_a = rng, rng_b = rng;
  const auto ua = a.Update(batch, lambdas, rng_a);
  const auto ub = b.Update(batch, lambdas, rng_b);
  EXPECT_EQ(ua.policy_loss, ub.policy_loss);
  EXPECT_EQ(a.Snapshot().SerializeAsString(), b.Snapshot().SerializeAsString());
}

TEST(MappoLearnerTest, ForcedAugmentationDoublesTheSamplesAndTrainsOnBothHalves) {
  proto::ExperimentConfig config = NavigationMappo(1);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 2, 3);
  learner::MappoLearner learner(config, collector.spec());
  std::mt19937_64 rng(1);
  rollout::EpisodeStats stats;
  const auto batch = collector.Collect(nn::EigenPolicy::FromSnapshot(learner.Snapshot()), 25, rng, &stats);
  const auto plain = learner.Update(batch, symmetry::Lambdas::Same(0, 0), rng);
  EXPECT_FALSE(plain.augmented);
  EXPECT_EQ(plain.samples, 2 * 25 * 3);
  EXPECT_EQ(plain.consistency_policy, 0.0);
  learner.set_forced_augmentation(2);
  const auto aug = learner.Update(batch, symmetry::Lambdas::Same(1, 1), rng);
  EXPECT_TRUE(aug.augmented);
  EXPECT_EQ(aug.augment_element, 2);
  EXPECT_EQ(aug.samples, 2 * 2 * 25 * 3);
  EXPECT_GT(aug.consistency_policy, 0.0);
  EXPECT_GT(aug.consistency_value, 0.0);
}

TEST(MappoLearnerTest, AnElementWithoutLambdaIsNeverUsed) {
  proto::ExperimentConfig config = NavigationMappo(1);
  config.mutable_mappo()->add_hidden_sizes(16);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 1, 3);
  learner::MappoLearner learner(config, collector.spec());
  std::mt19937_64 rng(4);
  rollout::EpisodeStats stats;
  const auto batch = collector.Collect(nn::EigenPolicy::FromSnapshot(learner.Snapshot()), 10, rng, &stats);
  symmetry::Lambdas lambdas = symmetry::Lambdas::Same(2.0 / 3, 1.0 / 3);
  lambdas.element_augment = {1, 0, 1};  // The half turn (element 1) is in C2.
  lambdas.element_loss = {0.5, 0, 0.5};
  std::set<int> used;
  int plain = 0;
  for (int i = 0; i < 24; ++i) {
    const auto u = learner.Update(batch, lambdas, rng);
    used.insert(u.augment_element);
    if (!u.augmented) {
      ++plain;
      EXPECT_EQ(u.consistency_policy, 0.0);  // Only the half turn is drawn without augmenting.
    } else {
      EXPECT_GT(u.consistency_policy, 0.0);
    }
  }
  EXPECT_EQ(used, (std::set<int>{0, 1, 3}));
  EXPECT_GT(plain, 0);
}

TEST(MappoLearnerTest, PseOverD4AugmentsWithReflectionsWhileSeKeepsRotations) {
  proto::ExperimentConfig config = NavigationMappo(1);
  config.set_variant(proto::PSE);
  config.mutable_symmetry()->set_group(proto::SymmetryConfig::D4);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 1, 3);
  learner::MappoLearner pse(config, collector.spec());
  ASSERT_EQ(pse.elements().size(), 7u);
  EXPECT_EQ(pse.elements()[3].Label(), "flip");
  std::mt19937_64 rng(6);
  rollout::EpisodeStats stats;
  const auto batch = collector.Collect(nn::EigenPolicy::FromSnapshot(pse.Snapshot()), 10, rng, &stats);
  pse.set_forced_augmentation(4);  // The reflection y → −y.
  const auto u = pse.Update(batch, symmetry::Lambdas::Same(1, 1), rng);
  EXPECT_EQ(u.augment_element, 4);
  EXPECT_EQ(u.samples, 2 * 10 * 3);
  EXPECT_GT(u.consistency_policy, 0.0);
  config.set_variant(proto::SE);
  EXPECT_EQ(learner::MappoLearner(config, collector.spec()).elements().size(), 3u);
}

TEST(MappoLearnerTest, EveryDrawableElementJoinsTheBatchWithCopiesZero) {
  proto::ExperimentConfig config = NavigationMappo(1);
  config.set_variant(proto::PSE);
  config.mutable_symmetry()->set_group(proto::SymmetryConfig::D4);
  config.mutable_symmetry()->set_element_draw(proto::SymmetryConfig::BY_LAMBDA);
  config.mutable_symmetry()->set_copies(0);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 1, 3);
  learner::MappoLearner learner(config, collector.spec());
  std::mt19937_64 rng(8);
  rollout::EpisodeStats stats;
  const auto batch = collector.Collect(nn::EigenPolicy::FromSnapshot(learner.Snapshot()), 10, rng, &stats);
  // All seven elements always augment: eight times the rows.
  const auto all = learner.Update(batch, symmetry::Lambdas::Same(1, 1), rng);
  EXPECT_TRUE(all.augmented);
  EXPECT_EQ(all.samples, 8 * 10 * 3);
  EXPECT_GT(all.consistency_policy, 0.0);
  EXPECT_TRUE(std::isfinite(all.policy_loss));
  // Only flip in C1: one copy, always flip.
  const symmetry::Lambdas flip_only = FlipOnly(0.5);
  for (int i = 0; i < 3; ++i) {
    const auto u = learner.Update(batch, flip_only, rng);
    EXPECT_EQ(u.augment_element, 4);
    EXPECT_EQ(u.samples, 2 * 10 * 3);
  }
}

// symmetry.augment IN_PLACE with λ1 = 1 on flip alone: every sample of every
// epoch is its flip copy, with its own advantage and old log-probability. On
// a batch whose states flip leaves unchanged (all zero, so the critic, the
// advantages and the value targets are the same either way) that is a
// baseline update on the flipped batch, up to the order of the rows' sums;
// with symmetry.in_place_lr_scale s, one at (1 + (s − 1)·λ1) × the rates, λ1
// the mean over the seven elements (1/7 here).
TEST(MappoLearnerTest, InPlaceAugmentationTrainsOnEachSamplesCopyInItsPlace) {
  proto::ExperimentConfig config = NavigationMappo(2);
  config.mutable_mappo()->set_num_minibatches(1);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 2, 3);
  learner::MappoLearner probe(config, collector.spec());
  std::mt19937_64 rng(12);
  rollout::EpisodeStats stats;
  rollout::RolloutBatch batch = collector.Collect(nn::EigenPolicy::FromSnapshot(probe.Snapshot()), 10, rng, &stats);
  batch.states.setZero();
  batch.next_states.setZero();
  const symmetry::GroupElement flip = symmetry::GroupElement::Reflection(0, 1);
  rollout::RolloutBatch flipped = batch;
  flipped.obs = learner::TransformObservations(collector.spec(), flip, batch.obs);
  flipped.actions = learner::TransformActions(collector.spec(), flip, batch.actions);
  const symmetry::Lambdas flip_only = FlipOnly(0);
  const Eigen::MatrixXf probe_obs = Eigen::MatrixXf::Random(6, collector.spec().obs_dim);

  for (double lr_scale : {1.0, 8.0}) {  // 8: the rates × 1 + 7/7 = 2.
    SCOPED_TRACE(lr_scale);
    proto::ExperimentConfig in_place = config;
    in_place.set_variant(proto::PSE);
    in_place.mutable_symmetry()->set_group(proto::SymmetryConfig::D4);
    in_place.mutable_symmetry()->set_augment(proto::SymmetryConfig::IN_PLACE);
    in_place.mutable_symmetry()->set_in_place_lr_scale(lr_scale);
    const double rate = 1 + (lr_scale - 1) * flip_only.augment;
    proto::ExperimentConfig scaled = config;
    scaled.mutable_mappo()->set_actor_lr(config.mappo().actor_lr() * rate);
    scaled.mutable_mappo()->set_critic_lr(config.mappo().critic_lr() * rate);
    learner::MappoLearner a(in_place, collector.spec()), b(scaled, collector.spec()), c(config, collector.spec());
    ASSERT_EQ(a.elements()[3].Label(), "flip");
    std::mt19937_64 rng_a(3), rng_b(3), rng_c(3);
    const auto ua = a.Update(batch, flip_only, rng_a);
    const auto ub = b.Update(flipped, symmetry::Lambdas::Same(0, 0), rng_b);
    const auto uc = c.Update(batch, symmetry::Lambdas::Same(0, 0), rng_c);
    EXPECT_TRUE(ua.augmented);
    EXPECT_EQ(ua.samples, 2 * 10 * 3);  // The baseline's rows: nothing joined.
    EXPECT_EQ(ua.consistency_policy, 0.0);
    EXPECT_NEAR(ua.policy_loss, ub.policy_loss, 1e-5);
    EXPECT_NEAR(ua.entropy, ub.entropy, 1e-5);
    EXPECT_NEAR(ua.value_loss, ub.value_loss, 1e-5);
    EXPECT_NEAR(ua.approx_kl, ub.approx_kl, 1e-6);
    // The networks after the update: the flipped batch's, not the batch's own.
    const Eigen::MatrixXf la = nn::EigenPolicy::FromSnapshot(a.Snapshot()).Forward(probe_obs);
    const Eigen::MatrixXf lb = nn::EigenPolicy::FromSnapshot(b.Snapshot()).Forward(probe_obs);
    const Eigen::MatrixXf lc = nn::EigenPolicy::FromSnapshot(c.Snapshot()).Forward(probe_obs);
    EXPECT_LT((la - lb).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_GT((la - lc).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_GT(std::abs(ua.entropy - uc.entropy), 1e-5);
  }
}

// The flat parameters of a learner's policy and critic, in snapshot order.
std::vector<float> FlatWeights(const learner::MappoLearner& learner) {
  const proto::WeightsSnapshot snapshot = learner.Snapshot();
  std::vector<float> flat;
  for (const proto::NamedTensor& t : snapshot.tensors()) flat.insert(flat.end(), t.data().begin(), t.data().end());
  return flat;
}

// symmetry.in_place_lr_scale follows λ1: with every element at λ1 = 1 the
// rates are s × mappo's (a equals b, which has 3 × the rates and no scale);
// in the next update, without copies (λ1 = 0, D in C2), a is back at mappo's
// rates, so its one Adam step is a third of b's from the same state.
TEST(MappoLearnerTest, InPlaceLrScaleFollowsLambda) {
  proto::ExperimentConfig config = InPlaceNavigationMappo();
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 2, 3);
  std::mt19937_64 rng(21);
  rollout::EpisodeStats stats;
  learner::MappoLearner probe(config, collector.spec());
  const rollout::RolloutBatch batch = collector.Collect(nn::EigenPolicy::FromSnapshot(probe.Snapshot()), 10, rng, &stats);
  proto::ExperimentConfig scaled = config, tripled = config;
  scaled.mutable_symmetry()->set_in_place_lr_scale(3.0);
  tripled.mutable_mappo()->set_actor_lr(config.mappo().actor_lr() * 3);
  tripled.mutable_mappo()->set_critic_lr(config.mappo().critic_lr() * 3);
  learner::MappoLearner a(scaled, collector.spec()), b(tripled, collector.spec());
  std::mt19937_64 rng_a(4), rng_b(4);
  const symmetry::Lambdas whole_orbit = symmetry::Lambdas::Same(1, 0);
  a.Update(batch, whole_orbit, rng_a);
  b.Update(batch, whole_orbit, rng_b);
  const std::vector<float> start = FlatWeights(a);
  ASSERT_EQ(start, FlatWeights(b));
  const symmetry::Lambdas none = symmetry::Lambdas::Same(0, 0);
  EXPECT_FALSE(a.Update(batch, none, rng_a).augmented);
  b.Update(batch, none, rng_b);
  const std::vector<float> after_a = FlatWeights(a), after_b = FlatWeights(b);
  int compared = 0;
  for (size_t i = 0; i < start.size(); ++i) {
    const double step_a = after_a[i] - start[i], step_b = after_b[i] - start[i];
    if (std::abs(step_b) < 1e-5) continue;  // Below float resolution's comfort.
    EXPECT_NEAR(step_b / step_a, 3.0, 0.05) << "parameter " << i;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

// symmetry.join_at_most: an in-place update with at most that many elements
// in C1 joins their copies instead, as pse-d4 does (every such element, by λ,
// the consistency terms on, mappo's rates whatever in_place_lr_scale says);
// with more elements in C1 it stays in place.
TEST(MappoLearnerTest, JoinAtMostJoinsTheCopiesWhenFewElementsAreInC1) {
  proto::ExperimentConfig hybrid = InPlaceNavigationMappo();
  hybrid.mutable_symmetry()->set_in_place_lr_scale(3.0);
  hybrid.mutable_symmetry()->set_join_at_most(1);
  proto::ExperimentConfig joined = NavigationMappo(1), in_place = hybrid;
  joined.mutable_mappo()->set_num_minibatches(1);
  joined.set_variant(proto::PSE);
  joined.mutable_symmetry()->set_group(proto::SymmetryConfig::D4);
  joined.mutable_symmetry()->set_element_draw(proto::SymmetryConfig::BY_LAMBDA);
  joined.mutable_symmetry()->set_copies(0);
  in_place.mutable_symmetry()->set_join_at_most(0);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 2, 3);
  std::mt19937_64 rng(21);
  rollout::EpisodeStats stats;
  learner::MappoLearner probe(hybrid, collector.spec());
  const rollout::RolloutBatch batch = collector.Collect(nn::EigenPolicy::FromSnapshot(probe.Snapshot()), 10, rng, &stats);
  const auto updated = [&](const proto::ExperimentConfig& config, const symmetry::Lambdas& lambdas, int* samples) {
    learner::MappoLearner learner(config, collector.spec());
    std::mt19937_64 update_rng(4);
    *samples = learner.Update(batch, lambdas, update_rng).samples;
    return FlatWeights(learner);
  };
  int hybrid_samples = 0, other_samples = 0;
  // Only flip in C1: pse-d4's update, its copy joined (twice the rows) and its consistency term on.
  const std::vector<float> flip_hybrid = updated(hybrid, FlipOnly(0.5), &hybrid_samples);
  EXPECT_EQ(flip_hybrid, updated(joined, FlipOnly(0.5), &other_samples));
  EXPECT_EQ(hybrid_samples, other_samples);
  EXPECT_EQ(hybrid_samples, 2 * batch.samples());
  EXPECT_NE(flip_hybrid, updated(in_place, FlipOnly(0.5), &other_samples));
  EXPECT_EQ(other_samples, batch.samples());
  // Two elements in C1: in place, at the scaled rates.
  symmetry::Lambdas two = FlipOnly(0.5);
  two.element_augment[0] = 1;
  two.augment = 2.0 / 7;
  EXPECT_EQ(updated(hybrid, two, &hybrid_samples), updated(in_place, two, &other_samples));
  EXPECT_EQ(hybrid_samples, batch.samples());
  // …unless join_at_most allows two: both copies join.
  proto::ExperimentConfig join_two = hybrid;
  join_two.mutable_symmetry()->set_join_at_most(2);
  EXPECT_EQ(updated(join_two, two, &hybrid_samples), updated(joined, two, &other_samples));
  EXPECT_EQ(hybrid_samples, 3 * batch.samples());
  // None in C1 (regime C2): no copies either way.
  const symmetry::Lambdas none = symmetry::Lambdas::Same(0, 0);
  EXPECT_EQ(updated(hybrid, none, &hybrid_samples), updated(in_place, none, &other_samples));
  EXPECT_EQ(hybrid_samples, batch.samples());
}

// A finite batch can still overflow a loss: a behaviour log-probability of
// −1e30 (a corrupt trajectory) makes PPO's ratio infinite and the actor's
// gradient NaN. That step is skipped and counted, and the actor keeps its
// weights (without the check they all became NaN); the critic, whose loss
// does not read log-probabilities, still steps.
TEST(MappoLearnerTest, AStepWithANonFiniteGradientIsSkippedAndCounted) {
  proto::ExperimentConfig config = NavigationMappo(1);
  config.mutable_mappo()->set_num_minibatches(1);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 2, 3);
  learner::MappoLearner learner(config, collector.spec());
  std::mt19937_64 rng(8);
  rollout::EpisodeStats stats;
  rollout::RolloutBatch batch = collector.Collect(nn::EigenPolicy::FromSnapshot(learner.Snapshot()), 10, rng, &stats);
  batch.log_probs.setConstant(-1e30f);
  learner.CheckBatch(batch);  // Finite: accepted.
  const Eigen::MatrixXf probe_obs = Eigen::MatrixXf::Random(6, collector.spec().obs_dim);
  const Eigen::MatrixXf before = nn::EigenPolicy::FromSnapshot(learner.Snapshot()).Forward(probe_obs);
  const std::vector<float> weights_before = FlatWeights(learner);
  const auto u = learner.Update(batch, symmetry::Lambdas::Same(0, 0), rng);
  EXPECT_EQ(u.skipped_steps, 1);  // The actor's one step; the critic's went.
  const std::vector<float> weights_after = FlatWeights(learner);
  EXPECT_TRUE(std::all_of(weights_after.begin(), weights_after.end(), [](float w) { return std::isfinite(w); }));
  EXPECT_NE(weights_before, weights_after);  // The critic stepped.
  EXPECT_EQ(nn::EigenPolicy::FromSnapshot(learner.Snapshot()).Forward(probe_obs), before);
  // The count is per call: a clean batch steps both.
  batch.log_probs.setConstant(std::log(0.2f));
  EXPECT_EQ(learner.Update(batch, symmetry::Lambdas::Same(0, 0), rng).skipped_steps, 0);
}

// symmetry.copy_anchor: a copy's ratio is against the sample's behaviour
// log-probability (SAMPLE, Eq. 5) or the old policy at the copy (COPY). With
// every sample replaced and behaviour log-probabilities that the policy does
// not have, SAMPLE's ratios all leave the clip range; COPY's start at 1.
TEST(MappoLearnerTest, ACopysRatioIsAnchoredWhereCopyAnchorSays) {
  proto::ExperimentConfig config = InPlaceNavigationMappo();
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 2, 3);
  std::mt19937_64 rng(5);
  rollout::EpisodeStats stats;
  learner::MappoLearner probe(config, collector.spec());
  rollout::RolloutBatch batch = collector.Collect(nn::EigenPolicy::FromSnapshot(probe.Snapshot()), 10, rng, &stats);
  batch.log_probs.setConstant(std::log(0.05f));  // The near-uniform policy gives ≈ 0.2 to each of 5 actions.
  const symmetry::Lambdas flip_only = FlipOnly(0);
  for (auto anchor : {proto::SymmetryConfig::SAMPLE, proto::SymmetryConfig::COPY}) {
    config.mutable_symmetry()->set_copy_anchor(anchor);
    learner::MappoLearner learner(config, collector.spec());
    std::mt19937_64 same(7);
    const auto u = learner.Update(batch, flip_only, same);
    if (anchor == proto::SymmetryConfig::SAMPLE) {
      EXPECT_EQ(u.clip_fraction, 1.0);
    } else {
      EXPECT_EQ(u.clip_fraction, 0.0);
      EXPECT_NEAR(u.approx_kl, 0.0, 1e-6);
    }
  }
}

// On the first minibatch the critic still is the old critic, so every clipped
// value equals the unclipped one — for the transformed copy too, if its clip
// anchor is V_old(g·s). (It used to be V_old(s), which clipped the copies'
// value gradient away.)
TEST(MappoLearnerTest, TheCopysValueClipIsAnchoredAtItsOwnOldValue) {
  double value_loss[2];
  for (int k = 0; k < 2; ++k) {
    proto::ExperimentConfig config = NavigationMappo(1);
    config.set_task(proto::FORMATION_CHANGE);
    config.set_variant(proto::PSE);
    config.mutable_symmetry()->set_group(proto::SymmetryConfig::D4);
    config.mutable_mappo()->set_num_minibatches(1);
    config.mutable_mappo()->set_value_clip_param(k == 0 ? 1e-6 : 1e6);
    rollout::RolloutCollector collector(proto::FORMATION_CHANGE, sim::EnvOptions{}, 1, 3);
    learner::MappoLearner learner(config, collector.spec());
    learner.set_forced_augmentation(4);  // A reflection: swaps wheels and relabels robots.
    std::mt19937_64 rng(2);
    rollout::EpisodeStats stats;
    const auto batch = collector.Collect(nn::EigenPolicy::FromSnapshot(learner.Snapshot()), 8, rng, &stats);
    value_loss[k] = learner.Update(batch, symmetry::Lambdas::Same(1, 0), rng).value_loss;
  }
  EXPECT_GT(value_loss[0], 0.0);
  EXPECT_NEAR(value_loss[0], value_loss[1], 1e-6 * value_loss[1]);
}

// The collector's demonstrations are the task's demonstrator acting at each
// state (formation change: the roundabout), with no behaviour log-probability.
TEST(RolloutCollectorTest, DemonstrationsAreTheDemonstratorsActions) {
  constexpr int kEnvs = 2, kSteps = 5;
  rollout::RolloutCollector collector(proto::FORMATION_CHANGE, sim::EnvOptions{}, kEnvs, 7);
  rollout::EpisodeStats stats;
  const rollout::RolloutBatch b = collector.CollectDemonstration(kSteps, &stats);
  auto task = sim::MakeTask(proto::FORMATION_CHANGE, sim::EnvOptions{});
  for (int e = 0; e < kEnvs; ++e) {
    sim::Env env(task, sim::EnvOptions{});
    env.Reset(7 + static_cast<uint64_t>(e));
    for (int t = 0; t < kSteps; ++t) {
      const int row = (t * kEnvs + e) * 8;
      const Eigen::MatrixXf demo = env.DemonstrationActions();
      ASSERT_TRUE(demo == b.actions.middleRows(row, 8)) << "step " << t << " env " << e;
      EXPECT_FALSE(demo.isApprox(env.ScriptedActions())) << "the roundabout is not the straight path";
      env.Step(demo);
    }
  }
  EXPECT_TRUE(b.log_probs.isZero());
}

// Imitation fits the actor's means to the demonstrated actions and the critic
// to their returns, leaves σ and k alone, and the PPO that follows starts
// from what it fitted.
TEST(MappoLearnerTest, ImitationFitsTheDemonstratorAndLeavesSigmaAndK) {
  proto::ExperimentConfig config;
  config.set_task(proto::FORMATION_CHANGE);
  config.set_algorithm(proto::MAPPO);
  rollout::RolloutCollector collector(proto::FORMATION_CHANGE, sim::EnvOptions{}, 4, 3);
  learner::MappoLearner learner(config, collector.spec());
  const proto::WeightsSnapshot before = learner.Snapshot();
  rollout::EpisodeStats stats;
  std::mt19937_64 rng(2);
  const rollout::RolloutBatch demo = collector.CollectDemonstration(50, &stats);
  const learner::ImitationStats first = learner.Imitate(demo, 1, rng);
  learner::ImitationStats last;
  for (int i = 0; i < 30; ++i) last = learner.Imitate(demo, 10, rng);
  EXPECT_GT(first.action_loss, 0.1);
  EXPECT_LT(last.action_loss, 0.25 * first.action_loss);
  EXPECT_LT(last.value_loss, first.value_loss);
  EXPECT_EQ(learner.iteration(), 0u);
  const proto::WeightsSnapshot after = learner.Snapshot();
  int sigmas = 0;
  for (int t = 0; t < after.tensors_size(); ++t) {
    if (after.tensors(t).name() != "actor.log_std") continue;
    ++sigmas;
    EXPECT_EQ(after.tensors(t).SerializeAsString(), before.tensors(t).SerializeAsString()) << "σ moved";
  }
  EXPECT_EQ(sigmas, 1);
  // The Eigen policy's means now are the demonstrated actions, near enough.
  const nn::EigenPolicy policy = nn::EigenPolicy::FromSnapshot(after);
  const Eigen::MatrixXf means = policy.Forward(demo.obs.topRows(64));
  const float error = (means - demo.actions.topRows(64)).cwiseAbs().mean();
  EXPECT_LT(error, 0.2f);
  std::printf("imitation: loss %.4f -> %.4f, mean |mean - demonstrated| %.3f\n", first.action_loss, last.action_loss, error);
}

// mappo.action_std: σ starts there and PPO's updates leave it there.
TEST(MappoLearnerTest, AFixedActionStdIsHeldThroughUpdates) {
  proto::ExperimentConfig config;
  config.set_task(proto::FORMATION_CHANGE);
  config.set_algorithm(proto::MAPPO);
  config.mutable_mappo()->set_ppo_epochs(3);
  config.mutable_mappo()->set_action_std(0.2);
  rollout::RolloutCollector collector(proto::FORMATION_CHANGE, sim::EnvOptions{}, 2, 3);
  learner::MappoLearner learner(config, collector.spec());
  auto log_std = [&] {
    const proto::WeightsSnapshot snapshot = learner.Snapshot();
    for (const auto& t : snapshot.tensors())
      if (t.name() == "actor.log_std") return std::vector<float>(t.data().begin(), t.data().end());
    return std::vector<float>();
  };
  ASSERT_EQ(log_std().size(), 2u);
  EXPECT_NEAR(log_std()[0], std::log(0.2f), 1e-6);
  const proto::WeightsSnapshot before = learner.Snapshot();
  std::mt19937_64 rng(3);
  rollout::EpisodeStats stats;
  for (int i = 0; i < 3; ++i) {
    const auto batch = collector.Collect(nn::EigenPolicy::FromSnapshot(learner.Snapshot()), 20, rng, &stats);
    learner.Update(batch, symmetry::Lambdas::Same(0, 0), rng);
  }
  EXPECT_EQ(log_std(), std::vector<float>(2, std::log(0.2f)));
  const proto::WeightsSnapshot after = learner.Snapshot();
  int changed = 0;
  for (int t = 0; t < after.tensors_size(); ++t) {
    changed += after.tensors(t).SerializeAsString() != before.tensors(t).SerializeAsString() ? 1 : 0;
  }
  EXPECT_GT(changed, 2) << "the means and the critic trained";
}

TEST(MappoLearnerTest, NonFiniteBatchIsRejected) {
  proto::ExperimentConfig config = NavigationMappo(0);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 1, 3);
  learner::MappoLearner learner(config, collector.spec());
  std::mt19937_64 rng(1);
  rollout::EpisodeStats stats;
  auto batch = collector.Collect(nn::EigenPolicy::FromSnapshot(learner.Snapshot()), 5, rng, &stats);
  batch.rewards(3) = std::nanf("");
  EXPECT_THROW(learner.Update(batch, symmetry::Lambdas{}, rng), Error);
}

}  // namespace
}  // namespace pse
