// The symmetry-degree estimator over paired transformed rollouts.
#include <gtest/gtest.h>

#include "core/error.h"

#include "rollout/symmetry_estimator.h"
#include "sim/make_env.h"
#include "tests/util/messages.h"

namespace pse::rollout {
namespace {

rollout::QuantifyResult Estimate(proto::Task task, double level, int samples) {
  rollout::QuantifyOptions o;
  o.task = task;
  o.env.level = level;
  o.samples = samples;
  o.seed = 3;
  return Quantify(o);
}

// Navigation's options at `level` with `samples` states and paired rollouts of `horizon` steps.
rollout::QuantifyOptions NavigationOptions(double level, int samples, int horizon) {
  rollout::QuantifyOptions o;
  o.task = proto::NAVIGATION;
  o.env.level = level;
  o.samples = samples;
  o.horizon = horizon;
  return o;
}

// A policy that always takes discrete action `action` (MPE: 0 stays, 1 pushes +x, …).
nn::EigenPolicy AlwaysAction(int obs_dim, int action) {
  proto::WeightsSnapshot w = testing::ConstantPolicyWeights(1, obs_dim);
  for (auto& t : *w.mutable_tensors()) {
    if (t.name() == "actor.head.bias") t.set_data(action, 50.f);
  }
  return nn::EigenPolicy::FromSnapshot(w);
}

TEST(QuantifyTest, APolicysOwnStatesAndActionsAreUsed) {
  const int obs_dim = sim::MakeEnv(proto::NAVIGATION, {})->spec().obs_dim;
  const nn::EigenPolicy stay = AlwaysAction(obs_dim, 0);
  rollout::QuantifyOptions o;
  o.task = proto::NAVIGATION;
  o.samples = 30;
  o.dihedral = true;
  o.policy = &stay;
  for (const auto& g : Quantify(o).per_element) EXPECT_DOUBLE_EQ(g.mean, 1.0);  // Level 0: any policy.
  // At level 4 robots that stay still move by the +x-biased noise alone, which no
  // rotation maps onto itself: D falls well below the random-action estimate.
  o.env.level = 4;
  const double staying = Quantify(o).d.mean;
  o.policy = nullptr;
  const double random = Quantify(o).d.mean;
  EXPECT_LT(staying, random - 0.1) << "staying " << staying << ", random " << random;
  // A policy for another task is refused by name.
  const nn::EigenPolicy wrong = AlwaysAction(obs_dim + 1, 0);
  o.policy = &wrong;
  try {
    Quantify(o);
    ADD_FAILURE() << "a policy of the wrong observation size was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("observations of size"), std::string::npos) << e.what();
  }
}

TEST(QuantifyTest, FormationChangeAtLevelZeroIsSymmetric) {
  const rollout::QuantifyResult r = Estimate(proto::FORMATION_CHANGE, 0.0, 60);
  EXPECT_GE(r.d.mean, 0.999);
  for (const auto& rot : r.per_element) EXPECT_GE(rot.mean, 0.999);
  EXPECT_NEAR(r.epsilon, 0.0, 1e-6);
  EXPECT_EQ(r.per_element[0].n, 60u);
}

TEST(QuantifyTest, DegreeFallsWithTheLevelForEveryTask) {
  for (proto::Task task : {proto::FORMATION_CHANGE, proto::NAVIGATION, proto::PREDATOR_PREY}) {
    double previous = 1.0 + 1e-12;
    double at_zero = 0, at_eight = 0;
    for (double level : {0.0, 2.0, 4.0, 8.0}) {
      const rollout::QuantifyResult r = Estimate(task, level, 60);
      EXPECT_LE(r.d.mean, previous) << sim::TaskName(task) << " level " << level;
      EXPECT_GT(r.d.mean, 0.0);
      previous = r.d.mean;
      if (level == 0) {
        at_zero = r.d.mean;
      } else {
        EXPECT_GT(r.bound, 0.0) << sim::TaskName(task);
      }
      if (level == 8) at_eight = r.d.mean;
    }
    EXPECT_LT(at_eight, at_zero - 0.01) << sim::TaskName(task);
  }
}

rollout::QuantifyResult EstimateNavigation(double level, double noise_bias) {
  rollout::QuantifyOptions o;
  o.task = proto::NAVIGATION;
  o.env.level = level;
  o.env.noise_bias = noise_bias;
  o.samples = 60;
  o.seed = 5;
  o.mmd_draws = 0;
  return Quantify(o);
}

double Of(const rollout::QuantifyResult& r, Quantity q, TwinNoise n) { return r.by_definition[q][n].mean; }

TEST(QuantifyTest, EveryDefinitionIsOneAtLevelZero) {
  for (proto::Task task : {proto::FORMATION_CHANGE, proto::NAVIGATION, proto::PREDATOR_PREY}) {
    const rollout::QuantifyResult r = Estimate(task, 0.0, 30);
    for (int q = 0; q < 2; ++q)
      for (int n = 0; n < 2; ++n) EXPECT_GE(r.by_definition[q][n].mean, 1.0 - 1e-9) << sim::TaskName(task) << q << n;
  }
}

TEST(QuantifyTest, ZeroMeanNoiseIsSymmetricOnlyWhenTheTwinSharesTheDraws) {
  // Isotropic zero-mean noise: the world is symmetric in distribution. With
  // independent draws the two sides still differ (the trap); with the draws
  // carried through g they agree to floating point.
  const rollout::QuantifyResult r = EstimateNavigation(4.0, 0.0);
  EXPECT_GE(Of(r, proto::SymmetryConfig::STATE_CHANGE, proto::SymmetryConfig::SHARED), 1.0 - 1e-9);
  EXPECT_GE(Of(r, proto::SymmetryConfig::NEXT_STATE, proto::SymmetryConfig::SHARED), 1.0 - 1e-9);
  EXPECT_LT(Of(r, proto::SymmetryConfig::STATE_CHANGE, proto::SymmetryConfig::INDEPENDENT), 0.95);
}

TEST(QuantifyTest, TheDefaultDegreeSeesABiasedNoiseThatEq3Hardly) {
  // The slope-like bias along +x breaks the world; the state change shows it
  // far more than the next state, which positions dominate.
  const rollout::QuantifyResult r = EstimateNavigation(4.0, 1.0);
  EXPECT_EQ(r.definition.Name(), "state_change/shared");
  EXPECT_LT(r.d.mean, 0.9);
  EXPECT_GT(r.d_eq3().mean, r.d.mean + 0.03);
  // A 180° turn reverses the bias: it breaks the world more than a quarter turn.
  EXPECT_LT(r.per_element[1].mean, r.per_element[0].mean);
  EXPECT_LT(r.per_element[1].mean, r.per_element[2].mean);
}

TEST(QuantifyTest, MeasureGivesTheDefinitionsDegreeAndEq3Beside) {
  sim::EnvOptions env;
  env.level = 4.0;
  auto task = sim::MakeTask(proto::NAVIGATION, env);
  sim::Env roller(task, env);
  rollout::PairedRollout pair(task, env);
  std::mt19937_64 rng(2);
  roller.Reset(7);
  for (int t = 0; t < 5; ++t) roller.Step(roller.RandomActions(rng));
  const proto::SimStateData state = roller.Save();
  const std::vector<Eigen::MatrixXf> actions = {roller.RandomActions(rng)};
  const auto g = symmetry::GroupElement::Rotation(2, task->spec().num_agents);
  std::mt19937_64 a(11), b(11);
  const auto eq3 = pair.Measure(state, actions, g, rollout::DegreeDefinition::Eq3(), a);
  const auto chosen = pair.Measure(state, actions, g, rollout::DegreeDefinition{}, b);
  EXPECT_EQ(eq3.d, eq3.d_eq3);
  EXPECT_EQ(chosen.d_eq3, eq3.d_eq3);  // Same side-A draws.
  EXPECT_LT(chosen.d, chosen.d_eq3);   // The half turn reverses the bias: the change shows it.
}

// States come from every step that leaves H actions before the time limit,
// the last one included (4-step episodes, H = 2: steps 0, 1 and 2).
TEST(QuantifyTest, StatesAreDrawnFromEveryStepThatLeavesTheHorizonsActions) {
  rollout::QuantifyOptions o = NavigationOptions(0.0, 60, 2);
  o.env.episode_length = 4;
  const rollout::QuantifyResult r = Quantify(o);
  ASSERT_EQ(r.sample_steps.size(), 60u);
  std::vector<int> count(4, 0);
  for (int step : r.sample_steps) {
    ASSERT_GE(step, 0);
    ASSERT_LE(step, 2) << "a state at step 3 leaves one action of two";
    ++count[static_cast<size_t>(step)];
  }
  for (int step = 0; step <= 2; ++step) EXPECT_GT(count[static_cast<size_t>(step)], 5) << "step " << step;
}

TEST(QuantifyTest, LongerHorizonsAreAccepted) {
  const rollout::QuantifyResult r = Quantify(NavigationOptions(2.0, 20, 3));
  EXPECT_GT(r.d.mean, 0.0);
  EXPECT_LT(r.d.mean, 1.0);
  EXPECT_NE(r.Json("navigation", 2.0).find("\"D_per_rotation\": ["), std::string::npos);
}

}  // namespace
}  // namespace pse::rollout
