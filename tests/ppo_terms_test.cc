#include <dlfcn.h>
#include <cstring>
#include <gtest/gtest.h>

#include "learner/mappo/mappo.h"
#include "learner/mappo/ppo_terms.h"
#include "learner/pse/augment.h"
#include "learner/pse/consistency.h"
#include "learner/pse/copies.h"
#include "nn/model_spec.h"
#include "nn/networks.h"
#include "sim/make_env.h"

namespace pse::learner {
namespace {

torch::Tensor T(std::vector<float> v) { return torch::tensor(v); }

TEST(PpoTermsTest, HuberMatchesHandValues) {
  const torch::Tensor h = Huber(T({0.5f, -2.0f, 12.0f}), 10.0);
  EXPECT_FLOAT_EQ(h[0].item<float>(), 0.125f);
  EXPECT_FLOAT_EQ(h[1].item<float>(), 2.0f);
  EXPECT_FLOAT_EQ(h[2].item<float>(), 10.0f * (12.0f - 5.0f));
}

TEST(PpoTermsTest, ClippedSurrogateMatchesHandValues) {
  // ratio 1.5 with A = 1 is clipped to 1.2; ratio 0.5 with A = −1 is clipped to 0.8 (min picks −0.8).
  const torch::Tensor loss = ClippedSurrogateLoss(T({1.5f, 0.5f, 1.0f}), T({1.0f, -1.0f, 2.0f}), 0.2);
  EXPECT_NEAR(loss.item<float>(), -(1.2 + -0.8 + 2.0) / 3.0, 1e-6);
}

TEST(PpoTermsTest, BehaviourWeightsArePiProxOverPiActorTruncated) {
  const torch::Tensor proximal = torch::log(torch::tensor({0.5, 0.2, 0.9, 0.3}));
  const torch::Tensor behaviour = torch::log(torch::tensor({0.5, 0.4, 0.3, 0.6}));
  const torch::Tensor w = BehaviourWeights(proximal, behaviour, 2.0);
  EXPECT_NEAR(w[0].item<double>(), 1.0, 1e-6) << "no lag: plain PPO";
  EXPECT_NEAR(w[1].item<double>(), 0.5, 1e-6);
  EXPECT_NEAR(w[2].item<double>(), 2.0, 1e-6) << "3.0, truncated at 2";
  EXPECT_NEAR(w[3].item<double>(), 0.5, 1e-6);
}

TEST(PpoTermsTest, ValueClippingTakesTheWorseOfClippedAndUnclipped) {
  // V = 2, V_old = 0, R = 3: clipped V = 0.2, errors −1 and −2.8 → max Huber = 0.5·2.8².
  const torch::Tensor loss = ClippedValueLoss(T({2.0f}), T({0.0f}), T({3.0f}), 0.2, 10.0);
  EXPECT_NEAR(loss.item<float>(), 0.5 * 2.8 * 2.8, 1e-5);
  // V = 0.1, V_old = 0, R = 3: inside the clip range both errors are −2.9.
  EXPECT_NEAR(ClippedValueLoss(T({0.1f}), T({0.0f}), T({3.0f}), 0.2, 10.0).item<float>(), 0.5 * 2.9 * 2.9, 1e-5);
}

// An MPE observation's 2-D slots summed: a vector that rotates with g.
torch::Tensor SumOfVectors(const torch::Tensor& obs) {
  return torch::stack({obs.slice(1, 0, obs.size(1), 2).sum(1), obs.slice(1, 1, obs.size(1), 2).sum(1)}, 1);
}

TEST(PpoTermsTest, ConsistencyIsZeroForAnEquivariantPolicyAndPositiveForARandomOne) {
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  torch::manual_seed(1);
  const torch::Tensor obs = torch::randn({16, spec.obs_dim});
  Eigen::MatrixXf obs_e(16, spec.obs_dim);
  for (int r = 0; r < 16; ++r)
    for (int c = 0; c < spec.obs_dim; ++c) obs_e(r, c) = obs[r][c].item<float>();
  for (const symmetry::GroupElement& g : symmetry::NonIdentityElements(true, 1)) {
    const std::string q = g.Label();
    Eigen::MatrixXf g_obs_e = TransformObservations(spec, g, obs_e);
    const torch::Tensor g_obs = torch::from_blob(Eigen::Matrix<float, -1, -1, Eigen::RowMajor>(g_obs_e).data(),
                                                 {16, spec.obs_dim}).clone();
    // logits_j = dir_j · v(o): equivariant by construction (dir of no-op, +x, −x, +y, −y).
    const torch::Tensor dirs = torch::tensor({0.f, 0.f, 1.f, 0.f, -1.f, 0.f, 0.f, 1.f, 0.f, -1.f}).view({5, 2});
    auto equivariant = [&](const torch::Tensor& o) { return SumOfVectors(o).matmul(dirs.t()); };
    const auto map = DiscreteActionMap(spec, g);
    EXPECT_LT(CategoricalConsistency(equivariant(g_obs), equivariant(obs), map).item<float>(), 1e-6) << q;
    const torch::Tensor w = torch::randn({spec.obs_dim, 5});
    EXPECT_GT(CategoricalConsistency(g_obs.matmul(w), obs.matmul(w), map).item<float>(), 1e-3) << q;
    // V(s) = ‖s‖² is invariant; a random linear V is not.
    EXPECT_LT(ValueConsistency(obs.pow(2).sum(1), g_obs.pow(2).sum(1)).item<float>(), 1e-6);
    const torch::Tensor u = torch::randn({spec.obs_dim});
    EXPECT_GT(ValueConsistency(obs.matmul(u), g_obs.matmul(u)).item<float>(), 1e-3);
  }
}

// The one weighting every learner uses: λ2_g / n per draw with a term, n the
// draws that have one; the stats get the terms' plain mean.
TEST(PpoTermsTest, ConsistencyTermsAreWeightedByEachDrawsLambdaOverTheirCount) {
  std::vector<learner::SymmetryDraw> draws(3);
  draws[0].loss_weight = 0.5;
  draws[1].augment = true;  // Augments only: no term, never asked for one.
  draws[2].loss_weight = 0.25;
  const std::vector<double> terms = {2.0, 100.0, 6.0};
  std::vector<size_t> asked;
  torch::Tensor loss = torch::tensor(1.0, torch::kFloat64);
  const torch::Tensor mean = learner::AddConsistencyTerms(&loss, draws, [&](size_t k) {
    asked.push_back(k);
    return torch::tensor(terms[k], torch::kFloat64);
  });
  EXPECT_EQ(asked, (std::vector<size_t>{0, 2}));
  EXPECT_DOUBLE_EQ(loss.item<double>(), 1.0 + 0.5 / 2 * 2.0 + 0.25 / 2 * 6.0);
  EXPECT_DOUBLE_EQ(mean.item<double>(), (2.0 + 6.0) / 2);

  draws.resize(2);
  draws[0].loss_weight = 0;  // No draw with a term: the loss stays, the mean is undefined.
  loss = torch::tensor(1.0, torch::kFloat64);
  EXPECT_FALSE(learner::AddConsistencyTerms(&loss, draws, [&](size_t) -> torch::Tensor {
                 ADD_FAILURE() << "asked for a term no draw has";
                 return {};
               }).defined());
  EXPECT_DOUBLE_EQ(loss.item<double>(), 1.0);
}

TEST(PpoTermsTest, GaussianConsistencyIsTheClosedFormKl) {
  const torch::Tensor mu_g = T({1.0f, 2.0f}).view({1, 2}), mu = T({0.0f, 0.0f}).view({1, 2});
  const torch::Tensor log_std = T({0.0f, std::log(2.0f)});
  EXPECT_NEAR(GaussianConsistency(mu_g, mu, log_std).item<float>(), 1.0 / 2.0 + 4.0 / (2.0 * 4.0), 1e-6);
  EXPECT_NEAR(GaussianConsistency(mu, mu, log_std).item<float>(), 0.0, 1e-9);
}

TEST(PpoTermsTest, GaussianConsistencyShapesTheMeansOnly) {
  const torch::Tensor mu_g = T({1.0f, 2.0f}).view({1, 2}).requires_grad_(true), mu = T({0.0f, 0.0f}).view({1, 2});
  const torch::Tensor log_std = T({0.0f, 0.5f}).requires_grad_(true);
  GaussianConsistency(mu_g, mu, log_std).backward();
  EXPECT_GT(mu_g.grad().abs().sum().item<float>(), 0.f);
  // Through σ the KL would only fall by widening the policy.
  ASSERT_FALSE(log_std.grad().defined() && log_std.grad().abs().sum().item<float>() != 0.f);
}

TEST(PpoTermsTest, GradientsReachEveryParameterThroughTheConsistencyLoss) {
  for (proto::Task task : {proto::NAVIGATION, proto::FORMATION_CHANGE}) {
    const sim::TaskSpec spec = sim::MakeTask(task)->spec();
    const bool discrete = spec.action.num_actions > 0;
    const proto::ModelSpec m = nn::MlpSpec(spec.obs_dim, spec.state_dim, discrete ? spec.action.num_actions : spec.action.dim,
                                           discrete, {16, 16}, /*feature_norm=*/true);
    nn::Actor actor(m);
    nn::Critic critic(m);
    torch::manual_seed(2);
    const torch::Tensor obs = torch::randn({8, spec.obs_dim}), obs_g = torch::randn({8, spec.obs_dim});
    const torch::Tensor s = torch::randn({4, spec.state_dim}), s_g = torch::randn({4, spec.state_dim});
    torch::Tensor s_pi;
    if (m.discrete_actions()) {
      s_pi = CategoricalConsistency(actor(obs_g), actor(obs), DiscreteActionMap(spec, symmetry::GroupElement::Rotation(1, 1)));
    } else {
      // Shift the transformed means so the KL also depends on σ.
      s_pi = GaussianConsistency(actor(obs_g) + 0.1, actor(obs), actor->log_std());
    }
    const torch::Tensor loss = s_pi + ValueConsistency(critic(s), critic(s_g));
    loss.backward();
    // A difference of two outputs of the same network cancels a constant added
    // at its output: the head bias and the last LayerNorm's bias (which only
    // shifts the head's output) get exactly zero gradient from S_V and from a
    // Gaussian S_π. Softmax over permuted logits does not cancel them.
    auto cancels = [](const std::string& name) { return name == "head.bias" || name == "ln1.bias"; };
    // And the Gaussian S_π leaves log σ alone by construction (GaussianConsistencyShapesTheMeansOnly).
    auto detached = [](const std::string& name) { return name == "log_std"; };
    for (auto& p : actor->named_parameters()) {
      if (detached(p.key())) {
        EXPECT_FALSE(p.value().grad().defined() && p.value().grad().abs().sum().item<float>() != 0.f) << p.key();
        continue;
      }
      ASSERT_TRUE(p.value().grad().defined()) << p.key();
      const float g = p.value().grad().abs().sum().item<float>();
      if (!m.discrete_actions() && cancels(p.key())) {
        EXPECT_LT(g, 1e-6f) << p.key();
      } else {
        EXPECT_GT(g, 0.f) << sim::TaskName(task) << " actor." << p.key();
      }
    }
    for (auto& p : critic->named_parameters()) {
      ASSERT_TRUE(p.value().grad().defined()) << p.key();
      const float g = p.value().grad().abs().sum().item<float>();
      if (cancels(p.key())) {
        EXPECT_LT(g, 1e-6f) << p.key();
      } else {
        EXPECT_GT(g, 0.f) << "critic." << p.key();
      }
    }
  }
}

// The one orchestration: a copy per draw that transforms, in draw order, each
// made under its own element and carrying action outputs through it.
TEST(PseCopiesTest, OneCopyPerTransformingDrawInDrawOrder) {
  const sim::TaskSpec nav = sim::MakeTask(proto::NAVIGATION)->spec();
  const std::vector<symmetry::GroupElement> elements = symmetry::NonIdentityElements(true, 1);
  std::vector<SymmetryDraw> draws(3);
  draws[0].element = 4;
  draws[0].loss_weight = 0.5;  // A term only.
  draws[1].element = 1;        // Neither: no copy.
  draws[2].element = 2;
  draws[2].augment = true;
  std::vector<std::string> made;
  const auto copies = MakeCopies<std::string>(nav, elements, draws, [&](const symmetry::GroupElement& g) {
    made.push_back(g.Label());
    return g.Label();
  });
  ASSERT_EQ(copies.size(), 2u);
  EXPECT_EQ(made, (std::vector<std::string>{elements[4].Label(), elements[2].Label()}));
  EXPECT_EQ(copies[0].batch, elements[4].Label());
  EXPECT_EQ(copies[1].draw.element, 2u);
  EXPECT_EQ(AugmentingCopies(copies), 1);
  EXPECT_EQ(FirstAugmentElement(copies), 3);
  ASSERT_EQ(DrawsOf(copies).size(), 2u);
  EXPECT_DOUBLE_EQ(DrawsOf(copies)[0].loss_weight, 0.5);

  // Discrete: columns move to their actions' images; continuous: rows turn by g's matrix.
  const symmetry::GroupElement rot90 = symmetry::GroupElement::Rotation(1, 1);
  const torch::Tensor logits = torch::randn({3, nav.action.num_actions});
  EXPECT_TRUE(torch::equal(ActionCarry(nav, rot90)(logits), CarryActionColumns(logits, DiscreteActionMap(nav, rot90))));
  EXPECT_EQ(ActionCarry(nav, rot90).action_map(), DiscreteActionMap(nav, rot90));
  const sim::TaskSpec fc = sim::MakeTask(proto::FORMATION_CHANGE)->spec();
  const symmetry::GroupElement flip = symmetry::GroupElement::Reflection(0, 1);
  const torch::Tensor wheels = torch::tensor({0.25f, -0.5f}).view({1, 2});
  const torch::Tensor carried = ActionCarry(fc, flip)(wheels);  // A reflection swaps the wheels.
  EXPECT_FLOAT_EQ(carried[0][0].item<float>(), -0.5f);
  EXPECT_FLOAT_EQ(carried[0][1].item<float>(), 0.25f);
  EXPECT_TRUE(ActionCarry(fc, flip).action_map().empty());
}

TEST(AugmentTest, TransformedSamplesCarryPermutedActionsAndRotatedObservations) {
  const sim::TaskSpec spec = sim::MakeTask(proto::NAVIGATION)->spec();
  Eigen::MatrixXf obs = Eigen::MatrixXf::Zero(2, spec.obs_dim);
  obs(0, 0) = 1;    // Velocity +x.
  obs(0, 2) = 0.5;  // Position x.
  obs(1, 3) = -2;   // Position −y.
  const symmetry::GroupElement rot90 = symmetry::GroupElement::Rotation(1, 1);
  const Eigen::MatrixXf g = TransformObservations(spec, rot90, obs);
  EXPECT_FLOAT_EQ(g(0, 1), 1);      // +x velocity -> +y.
  EXPECT_FLOAT_EQ(g(0, 3), 0.5);    // x position -> y.
  EXPECT_FLOAT_EQ(g(1, 2), 2);      // −y -> +x.
  Eigen::MatrixXf actions(5, 1);
  actions << 0, 1, 2, 3, 4;
  const Eigen::MatrixXf ga = TransformActions(spec, rot90, actions);
  EXPECT_EQ(ga(1, 0), 3);  // +x -> +y
  EXPECT_EQ(ga(2, 0), 4);  // −x -> −y
  EXPECT_EQ(ga(3, 0), 2);  // +y -> −x
  EXPECT_EQ(ga(4, 0), 1);  // −y -> +x
  const sim::TaskSpec fc = sim::MakeTask(proto::FORMATION_CHANGE)->spec();
  const Eigen::MatrixXf wheels = Eigen::MatrixXf::Random(3, 2);
  EXPECT_EQ(TransformActions(fc, rot90, wheels), wheels);  // Body-frame commands do not rotate.
  // A reflection: ±y swap, the wheels swap, a velocity's y flips.
  const symmetry::GroupElement flip = symmetry::GroupElement::Reflection(0, 1);
  const Eigen::MatrixXf fa = TransformActions(spec, flip, actions);
  EXPECT_EQ(fa(3, 0), 4);
  EXPECT_EQ(fa(1, 0), 1);
  EXPECT_EQ(TransformActions(fc, flip, wheels).col(0), wheels.col(1));
  EXPECT_FLOAT_EQ(TransformObservations(spec, flip, obs)(1, 3), 2);  // Position −y -> +y.
}

// Robot i of formation change always starts at slot i and drives to the
// opposite one; a symmetric copy of the global state must keep it so (the
// critic never sees robots on each other's blocks).
TEST(AugmentTest, FormationChangeCopiesKeepEveryRobotOnItsOwnSlot) {
  auto env = sim::MakeEnv(proto::FORMATION_CHANGE, {});
  env->Reset(7);
  const sim::TaskSpec& spec = env->spec();
  const Eigen::MatrixXf s = env->State().transpose();
  const int block = spec.state_layout.agent_block_size();
  for (const symmetry::GroupElement& g : symmetry::NonIdentityElements(true, 1)) {
    const Eigen::MatrixXf gs = TransformStates(spec, g, s);
    for (int i = 0; i < spec.num_agents; ++i) {
      EXPECT_EQ(gs.block(0, i * block + 6, 1, 2), s.block(0, i * block + 6, 1, 2)) << g.Label() << " robot " << i;
      EXPECT_LT((gs.block(0, i * block, 1, 2) - s.block(0, i * block, 1, 2)).norm(), 0.05) << g.Label() << " robot " << i;
    }
    EXPECT_EQ(TransformStates(spec, g.Inverse(), gs), s) << g.Label();
  }
  // Interchangeable agents (random starts) are not relabelled.
  const sim::TaskSpec nav = sim::MakeTask(proto::NAVIGATION)->spec();
  ASSERT_TRUE(nav.agent_anchors.empty());
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(2, nav.state_dim);
  const symmetry::GroupElement rot90 = symmetry::GroupElement::Rotation(1, nav.num_agents);
  EXPECT_EQ(TransformStates(nav, rot90, x).row(0), rot90.Apply(nav.state_layout, Eigen::VectorXf(x.row(0).transpose())).transpose());
}

// The batch transforms gather signed columns (augment.cc); they must give the
// per-row Apply's values bit for bit, or committed runs would not replay.
TEST(AugmentTest, BatchTransformsEqualTheRowByRowGroupActionOnEveryTask) {
  for (proto::Task task : {proto::NAVIGATION, proto::PREDATOR_PREY, proto::FORMATION_CHANGE, proto::WILDLIFE}) {
    const sim::TaskSpec spec = sim::MakeTask(task)->spec();
    const Eigen::MatrixXf obs = Eigen::MatrixXf::Random(7, spec.obs_dim);
    const Eigen::MatrixXf states = Eigen::MatrixXf::Random(5, spec.state_dim);
    for (const symmetry::GroupElement& g : symmetry::NonIdentityElements(true, 1)) {
      const Eigen::MatrixXf go = TransformObservations(spec, g, obs), gs = TransformStates(spec, g, states);
      const symmetry::GroupElement g_obs = g.SpatialPart(spec.obs_layout.agents);
      for (Eigen::Index r = 0; r < obs.rows(); ++r) {
        const Eigen::VectorXf want = g_obs.Apply(spec.obs_layout, Eigen::VectorXf(obs.row(r).transpose()));
        const Eigen::RowVectorXf got = go.row(r);  // Bit for bit: −0 and +0 differ here.
        ASSERT_EQ(std::memcmp(got.data(), want.data(), sizeof(float) * static_cast<size_t>(want.size())), 0)
            << spec.name << " " << g.Label() << " obs row " << r;
      }
      // States relabel robots with fixed roles; the inverse undoes the copy exactly.
      ASSERT_EQ(TransformStates(spec, g.Inverse(), gs), states) << spec.name << " " << g.Label();
    }
  }
}

}  // namespace
}  // namespace pse::learner

TEST(LearnerThreadsTest, ReachTheBlasUnderLibTorch) {
  // Debian's OpenBLAS keeps a spinning thread per core unless told otherwise.
  using GetBlasThreads = int (*)();
  const auto get = reinterpret_cast<GetBlasThreads>(::dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  if (get == nullptr) GTEST_SKIP() << "the BLAS under LibTorch is not OpenBLAS";
  pse::learner::SetLearnerThreads(1);
  EXPECT_EQ(get(), 1);
  EXPECT_EQ(torch::get_num_threads(), 1);
  pse::learner::SetLearnerThreads(2);
  EXPECT_EQ(get(), 2);
  pse::learner::SetLearnerThreads(1);
}
