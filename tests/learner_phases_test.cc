// pse up's learner shares: what a row says the learner did with its time.
#include "tools/learner_phases.h"

#include <gtest/gtest.h>

namespace pse::tools {
namespace {

std::string Body(double wait, double prepare, double update) {
  return "# TYPE pse_learner_seconds_total counter\npse_learner_seconds_total{phase=\"wait\"} " + std::to_string(wait) +
         "\npse_learner_seconds_total{phase=\"prepare\"} " + std::to_string(prepare) +
         "\npse_learner_seconds_total{phase=\"update\"} " + std::to_string(update) + "\n";
}

TEST(LearnerPhasesTest, SharesAreOfTheTimeBetweenTheReadings) {
  const auto a = ReadLearnerPhases(Body(1.0, 0.5, 8.0), 10.0, 0);
  const auto b = ReadLearnerPhases(Body(1.2, 0.55, 9.7), 12.0, 0);
  ASSERT_TRUE(a && b);
  const auto s = SharesBetween(*a, *b);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->wait, 0.1, 1e-6);   // 0.2 s of 2.
  EXPECT_NEAR(s->update, 0.85, 1e-6);  // 1.7 s of 2.
}

TEST(LearnerPhasesTest, APhaseCountedAtItsEndKeepsTheSumAtMostOne) {
  // A wait that began before the first reading ends in this window: 1.5 s of
  // wait and 0.9 s of update counted in 2 s.
  const auto s = SharesBetween({10, 0, 1.0, 0, 8.0}, {12, 0, 2.5, 0, 8.9});
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->wait + s->update, 1.0, 1e-12);
  EXPECT_NEAR(s->wait, 1.5 / 2.4, 1e-12);
}

TEST(LearnerPhasesTest, NoSharesAcrossARestartAFailedScrapeOrCountersThatWentBack) {
  EXPECT_FALSE(ReadLearnerPhases("", 5, 0)) << "a failed scrape";
  EXPECT_FALSE(ReadLearnerPhases("pse_learner_seconds_total{phase=\"wait\"} 1\n", 5, 0)) << "phases missing";
  const LearnerPhases before{10, 0, 3, 1, 30};
  EXPECT_FALSE(SharesBetween(before, {12, 1, 0.1, 0, 0.5})) << "a restarted learner counts from 0";
  EXPECT_FALSE(SharesBetween(before, {12, 0, 2, 1, 31})) << "a counter went back";
  EXPECT_FALSE(SharesBetween(before, {10, 0, 3, 1, 30})) << "no time between";
}

}  // namespace
}  // namespace pse::tools
