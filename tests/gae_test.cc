#include <gtest/gtest.h>

#include "core/error.h"
#include "learner/mappo/gae.h"
#include "symmetry/schedule.h"

namespace pse::learner {
namespace {

TEST(GaeTest, MatchesHandComputedValuesWithADone) {
  // T = 3, one env, one agent; the episode ends after t = 1.
  Eigen::VectorXf r(3), v(3), done(3), next(1);
  r << 1, 2, 3;
  v << 0.5, 1.0, 1.5;
  done << 0, 1, 0;
  next << 2.0;
  const double g = 0.9, l = 0.8;
  const Eigen::VectorXf adv = ComputeGae(r, v, done, next, 3, 1, 1, g, l);
  const double d2 = 3 + g * 2.0 - 1.5;         // Bootstrapped from the state after the rollout.
  const double d1 = 2 - 1.0;                    // Terminal: no bootstrap.
  const double d0 = 1 + g * 1.0 - 0.5;
  EXPECT_NEAR(adv(2), d2, 1e-6);
  EXPECT_NEAR(adv(1), d1, 1e-6);                // Nothing flows back across the episode end.
  EXPECT_NEAR(adv(0), d0 + g * l * d1, 1e-6);
}

TEST(GaeTest, RowsAreTimeEnvAgent) {
  // T = 2, E = 2, N = 2: each (env, agent) chain is independent.
  Eigen::VectorXf r = Eigen::VectorXf::LinSpaced(8, 1, 8), v = Eigen::VectorXf::Zero(8), done = Eigen::VectorXf::Zero(4);
  Eigen::VectorXf next = Eigen::VectorXf::Zero(4);
  const Eigen::VectorXf adv = ComputeGae(r, v, done, next, 2, 2, 2, 1.0, 1.0);
  // Row ((t·E + e)·N + i): env 1, agent 0 is rows 2 (t=0) and 6 (t=1).
  EXPECT_FLOAT_EQ(adv(6), 7);
  EXPECT_FLOAT_EQ(adv(2), 3 + 7);
  EXPECT_THROW(ComputeGae(r, v, done, next, 3, 2, 2, 1, 1), pse::Error);
}

TEST(ValueNormalizerTest, NormalizesAndRoundTrips) {
  ValueNormalizer norm(0.9);
  Eigen::VectorXf x(4);
  x << 10, 12, 14, 16;
  for (int i = 0; i < 200; ++i) norm.Update(x);
  EXPECT_NEAR(norm.mean(), 13.0, 1e-3);
  EXPECT_NEAR(norm.stddev(), std::sqrt(5.0), 1e-3);
  EXPECT_TRUE(norm.Denormalize(norm.Normalize(x)).isApprox(x, 1e-5f));
  ValueNormalizer copy;
  copy.SetState(norm.State());
  EXPECT_EQ(copy.Normalize(x), norm.Normalize(x));
}

TEST(ScheduleTest, LambdasFollowEquationFourAndTheRegimes) {
  symmetry::ScheduleParams p;
  p.beta_augment = 0.01;
  p.beta_loss = 0.001;
  p.d_threshold = 0.6;
  const auto l = symmetry::ComputeLambdas(p, 0.9, 100);
  EXPECT_NEAR(l.augment, 0.9 * std::exp(-1.0), 1e-12);
  EXPECT_NEAR(l.loss, 0.9 * std::exp(-0.1), 1e-12);
  EXPECT_TRUE(l.partial_symmetry);
  const auto c2 = symmetry::ComputeLambdas(p, 0.5, 0);  // Below the threshold: no symmetry.
  EXPECT_EQ(c2.augment, 0.0);
  EXPECT_EQ(c2.loss, 0.0);
  EXPECT_FALSE(c2.partial_symmetry);
  p.variant = proto::SE;
  EXPECT_EQ(symmetry::ComputeLambdas(p, 0.1, 5000).augment, 0.5);  // Fixed, D ignored.
  EXPECT_EQ(symmetry::ComputeLambdas(p, 0.1, 5000).loss, 0.5);
  p.variant = proto::BASELINE;
  EXPECT_EQ(symmetry::ComputeLambdas(p, 1.0, 0).augment, 0.0);
  EXPECT_EQ(symmetry::ComputeLambdas(p, 1.0, 0).loss, 0.0);
}

TEST(ScheduleTest, PerElementLambdasUseEachElementsOwnDegree) {
  symmetry::ScheduleParams p;
  p.beta_augment = 0.01;
  p.beta_loss = 0.001;
  p.d_threshold = 0.6;
  const std::vector<double> d = {0.9, 0.5, 0.8};  // The half turn is in C2.
  const auto off = symmetry::ComputeElementLambdas(p, 0.733, d, 100);  // per_element off: the mean D.
  EXPECT_TRUE(off.element_augment.empty());
  EXPECT_NEAR(off.augment, 0.733 * std::exp(-1.0), 1e-12);
  EXPECT_EQ(off.AugmentFor(1), off.augment);
  p.per_element = true;
  const auto l = symmetry::ComputeElementLambdas(p, 0.733, d, 100);
  ASSERT_EQ(l.element_augment.size(), 3u);
  EXPECT_NEAR(l.AugmentFor(0), 0.9 * std::exp(-1.0), 1e-12);
  EXPECT_EQ(l.AugmentFor(1), 0.0);
  EXPECT_EQ(l.LossFor(1), 0.0);
  EXPECT_NEAR(l.LossFor(2), 0.8 * std::exp(-0.1), 1e-12);
  EXPECT_NEAR(l.augment, (0.9 + 0.8) * std::exp(-1.0) / 3, 1e-12);
  EXPECT_TRUE(l.partial_symmetry);
  EXPECT_FALSE(symmetry::ComputeElementLambdas(p, 0.5, {0.5, 0.4, 0.5}, 0).partial_symmetry);
  EXPECT_EQ(symmetry::ComputeElementLambdas(p, 0.733, {}, 100).augment, off.augment);  // No per-element D yet.
}

}  // namespace
}  // namespace pse::learner
