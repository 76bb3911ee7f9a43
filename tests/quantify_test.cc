// The symmetry-degree estimator over paired transformed rollouts.
#include <gtest/gtest.h>

#include "quantifier/estimator.h"
#include "sim/make_env.h"

namespace pse::quantifier {
namespace {

QuantifyResult Estimate(proto::Task task, double level, int samples) {
  QuantifyOptions o;
  o.task = task;
  o.env.level = level;
  o.samples = samples;
  o.seed = 3;
  return Quantify(o);
}

TEST(QuantifyTest, FormationChangeAtLevelZeroIsSymmetric) {
  const QuantifyResult r = Estimate(proto::FORMATION_CHANGE, 0.0, 60);
  EXPECT_GE(r.d.mean, 0.999);
  for (const auto& rot : r.per_rotation) EXPECT_GE(rot.mean, 0.999);
  EXPECT_NEAR(r.epsilon, 0.0, 1e-6);
  EXPECT_EQ(r.per_rotation[0].n, 60u);
}

TEST(QuantifyTest, DegreeFallsWithTheLevelForEveryTask) {
  for (proto::Task task : {proto::FORMATION_CHANGE, proto::NAVIGATION, proto::PREDATOR_PREY}) {
    double previous = 1.0 + 1e-12;
    double at_zero = 0, at_eight = 0;
    for (double level : {0.0, 2.0, 4.0, 8.0}) {
      const QuantifyResult r = Estimate(task, level, 60);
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

TEST(QuantifyTest, LongerHorizonsAreAccepted) {
  QuantifyOptions o;
  o.task = proto::NAVIGATION;
  o.env.level = 2.0;
  o.samples = 20;
  o.horizon = 3;
  const QuantifyResult r = Quantify(o);
  EXPECT_GT(r.d.mean, 0.0);
  EXPECT_LT(r.d.mean, 1.0);
  EXPECT_NE(r.Json("navigation", 2.0).find("\"D_per_rotation\": ["), std::string::npos);
}

}  // namespace
}  // namespace pse::quantifier
