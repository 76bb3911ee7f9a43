// Wildlife's networks inside MAPPO: MPN / EQ-MPN snapshots act through
// LibTorch in `pse train` and are refused by the Eigen path; checkpoints
// round-trip; PSE's transformed copies reach the graph networks; and an
// equivariant network makes the consistency terms vanish, which is the link
// between EQ-MPN (symmetry built in) and MPN-PSE (symmetry taught).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/config/config.h"
#include "core/error.h"
#include "learner/mappo/mappo.h"
#include "nn/eigen_policy.h"
#include "nn/graph_networks.h"
#include "nn/torch_policy.h"
#include "rollout/rollout.h"
#include "sim/make_env.h"

namespace pse {
namespace {

proto::ExperimentConfig WildlifeMappo(proto::Network network) {
  proto::ExperimentConfig config;
  config.set_task(proto::WILDLIFE);
  config.set_algorithm(proto::MAPPO);
  config.mutable_env()->set_grid_size(5);
  config.mutable_mappo()->set_network(network);
  config.mutable_mappo()->set_ppo_epochs(1);
  config.mutable_mappo()->set_num_minibatches(2);
  return config;
}

rollout::RolloutCollector Collector(const proto::ExperimentConfig& config) {
  return rollout::RolloutCollector(proto::WILDLIFE, sim::EnvOptionsFromConfig(config), 2, 3);
}

TEST(WildlifeLearnerTest, GraphSnapshotsActThroughLibTorchAndTheEigenPathRefusesThem) {
  for (proto::Network network : {proto::MPN, proto::EQ_MPN}) {
    const proto::ExperimentConfig config = WildlifeMappo(network);
    rollout::RolloutCollector collector = Collector(config);
    learner::MappoLearner learner(config, collector.spec());
    const proto::WeightsSnapshot snapshot = learner.Snapshot();
    EXPECT_EQ(snapshot.spec().network(), network);
    EXPECT_EQ(snapshot.spec().image_side(), 15u);
    EXPECT_EQ(snapshot.spec().graph().channels_size(), 2) << "sizes are written out in full";
    try {
      nn::EigenPolicy::FromSnapshot(snapshot);
      ADD_FAILURE() << "the Eigen path took a graph network";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("LibTorch only"), std::string::npos) << e.what();
    }
    const std::unique_ptr<nn::Policy> policy = nn::MakePolicy(snapshot);
    auto env = sim::MakeEnv(proto::WILDLIFE, sim::EnvOptionsFromConfig(config));
    env->Reset(4);
    const Eigen::MatrixXf logits = policy->Forward(env->Observations());
    ASSERT_EQ(logits.rows(), 3);
    ASSERT_EQ(logits.cols(), 5);
    EXPECT_TRUE(logits.allFinite());
    // The first policy is near uniform (policy heads start at 1 % scale).
    EXPECT_LT(logits.cwiseAbs().maxCoeff(), 0.5f);
    std::mt19937_64 rng(2);
    rollout::EpisodeStats stats;
    const rollout::RolloutBatch batch = collector.Collect(*policy, 5, rng, &stats);
    EXPECT_EQ(batch.samples(), 5 * 2 * 3);
  }
}

TEST(WildlifeLearnerTest, CheckpointRoundTripContinuesIdentically) {
  proto::ExperimentConfig config = WildlifeMappo(proto::EQ_MPN);
  rollout::RolloutCollector collector = Collector(config);
  learner::MappoLearner a(config, collector.spec());
  std::mt19937_64 rng(9);
  rollout::EpisodeStats stats;
  const symmetry::Lambdas none = symmetry::Lambdas::Same(0, 0);
  a.Update(collector.Collect(*nn::MakePolicy(a.Snapshot()), 5, rng, &stats), none, rng);
  proto::Checkpoint c;
  a.Save(&c);
  config.set_seed(77);
  learner::MappoLearner b(config, collector.spec());
  b.Load(c);
  const rollout::RolloutBatch batch = collector.Collect(*nn::MakePolicy(a.Snapshot()), 5, rng, &stats);
  std::mt19937_64 rng_a = rng, rng_b = rng;
  EXPECT_EQ(a.Update(batch, none, rng_a).policy_loss, b.Update(batch, none, rng_b).policy_loss);
  EXPECT_EQ(a.Snapshot().SerializeAsString(), b.Snapshot().SerializeAsString());
}

// S_π = KL[π(g·o) ‖ g·π(o)] and S_V = (V(g·s) − V(s))²: zero for an exactly
// equivariant actor and invariant critic, positive for MPN.
TEST(WildlifeLearnerTest, ConsistencyTermsVanishForEqMpnOnly) {
  for (proto::Network network : {proto::MPN, proto::EQ_MPN}) {
    proto::ExperimentConfig config = WildlifeMappo(network);
    config.set_variant(proto::PSE);
    rollout::RolloutCollector collector = Collector(config);
    learner::MappoLearner learner(config, collector.spec());
    std::mt19937_64 rng(5);
    rollout::EpisodeStats stats;
    const rollout::RolloutBatch batch = collector.Collect(*nn::MakePolicy(learner.Snapshot()), 5, rng, &stats);
    learner.set_forced_augmentation(1);  // A quarter turn: images rot90, moves cycled.
    const learner::UpdateStats u = learner.Update(batch, symmetry::Lambdas::Same(1, 1), rng);
    EXPECT_TRUE(u.augmented);
    EXPECT_EQ(u.samples, 2 * 5 * 2 * 3);
    const std::string name = proto::Network_Name(network);
    std::printf("%s: S_pi %.3g, S_V %.3g\n", name.c_str(), u.consistency_policy, u.consistency_value);
    if (network == proto::EQ_MPN) {
      // Float rounding only (KL can come out a hair below 0); MPN sits 100× above.
      EXPECT_LT(std::abs(u.consistency_policy), 1e-7) << name;
      EXPECT_LT(u.consistency_value, 1e-10) << name;
    } else {
      EXPECT_GT(u.consistency_policy, 1e-7) << name;
      EXPECT_GT(u.consistency_value, 1e-8) << name;
    }
  }
}

// EQ-MPN's group action is the environment's: the symmetry group's image
// slot (rot90), position slot and action map, on real observations, with a
// full-scale policy head so that probabilities move.
TEST(WildlifeLearnerTest, EqMpnIsEquivariantUnderTheEnvironmentsOwnGroupAction) {
  auto env = sim::MakeEnv(proto::WILDLIFE, sim::EnvOptionsFromConfig(WildlifeMappo(proto::EQ_MPN)));
  const sim::TaskSpec& spec = env->spec();
  nn::GraphNetOptions o;
  o.image_side = spec.obs_layout.image_side;
  o.equivariant = true;
  o.policy_head_scale = 1.0;
  torch::manual_seed(4);
  nn::GraphPolicy policy(o);
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  auto probabilities = [&](const Eigen::MatrixXf& obs) {
    RowMatrix rows = obs;
    torch::NoGradGuard no_grad;
    const torch::Tensor p = torch::softmax(policy(torch::from_blob(rows.data(), {rows.rows(), rows.cols()})), 1);
    return Eigen::MatrixXf(Eigen::Map<const RowMatrix>(p.contiguous().data_ptr<float>(), p.size(0), p.size(1)));
  };
  double worst = 0, moved = 0;
  for (int s = 0; s < 20; ++s) {
    env->Reset(static_cast<uint64_t>(s));
    const Eigen::MatrixXf obs = env->Observations(), p = probabilities(obs);
    for (int q = 1; q < 4; ++q) {
      const symmetry::GroupElement g = symmetry::GroupElement::Rotation(q, 3);
      const Eigen::MatrixXf pg = probabilities(g.ApplyRows(spec.obs_layout, obs));
      for (int i = 0; i < 3; ++i)
        for (int a = 0; a < 5; ++a) {
          worst = std::max(worst, double(std::abs(pg(i, g.MapDiscreteAction(spec.action, a)) - p(i, a))));
          moved = std::max(moved, double(std::abs(pg(i, a) - p(i, a))));
        }
    }
  }
  std::printf("EQ-MPN on environment observations: largest |π(g·o)[g·a] − π(o)[a]| %.2g (unmapped: %.2g)\n", worst, moved);
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(moved, 1e-3);
}

TEST(WildlifeLearnerTest, GraphNetworksNeedImagesAndTheServicesRefuseThem) {
  proto::ExperimentConfig config = WildlifeMappo(proto::MPN);
  config.set_task(proto::NAVIGATION);
  EXPECT_THROW(learner::MappoLearner(config, sim::MakeTaskSpec(proto::NAVIGATION)), Error);
  config.set_task(proto::WILDLIFE);
  try {
    config::CheckServicesCanRun(config);
    ADD_FAILURE() << "services accepted an MPN config";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pse train"), std::string::npos) << e.what();
  }
  config.mutable_mappo()->set_network(proto::MLP);
  EXPECT_NO_THROW(config::CheckServicesCanRun(config));
}

}  // namespace
}  // namespace pse
