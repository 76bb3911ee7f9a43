// The experiment grid's numbers: final return, steps to reach the baseline's
// final return, and the summary JSON, on hand-made curves.
#include "tools/grid_summary.h"

#include <gtest/gtest.h>

namespace pse::tools {
namespace {

Curve Ramp(int points, double from, double to) {
  Curve c;
  for (int i = 0; i < points; ++i) c.emplace_back(1000.0 * (i + 1), from + (to - from) * i / (points - 1));
  return c;
}

TEST(GridSummary, FinalIsTheMeanOfTheLastTenPercent) {
  Curve c = Ramp(20, 0, 19);  // Returns 0, 1, …, 19.
  EXPECT_DOUBLE_EQ(FinalReturn(c), 18.5);  // Mean of the last 2 points.
  c.back().second = 100;                   // One noisy iteration moves it by half, not all the way.
  EXPECT_DOUBLE_EQ(FinalReturn(c), (18 + 100) / 2.0);
  EXPECT_DOUBLE_EQ(FinalReturn(Ramp(3, 5, 7)), 7);  // Fewer than 10 points: the last one.
  EXPECT_DOUBLE_EQ(FinalReturn({}), 0);
}

TEST(GridSummary, StepsToReachUseTheTrailingMean) {
  Curve c = Ramp(20, 0, 19);
  // The trailing mean of 2 points at point i is i − 0.5: 10 is first reached at i = 11.
  EXPECT_DOUBLE_EQ(*StepsToReach(c, 10), 12000);
  c[3].second = 50;  // A single spike: trailing mean (2 + 50) / 2 = 26 at i = 3, (50 + 4) / 2 = 27 at i = 4.
  EXPECT_DOUBLE_EQ(*StepsToReach(c, 26), 4000);
  EXPECT_FALSE(StepsToReach(c, 1000).has_value());
}

TEST(GridSummary, JsonPairsVariantsWithTheBaselineBySeed) {
  std::vector<GridRun> runs;
  for (int seed : {1, 2}) {
    runs.push_back({"baseline", 0, seed, Ramp(10, 0, 10 + seed)});
    runs.push_back({"pse", 0, seed, Ramp(10, 0, 13 + seed)});
  }
  const std::string json = GridSummaryJson(runs, "NAVIGATION");
  EXPECT_NE(json.find("\"task\": \"NAVIGATION\""), std::string::npos) << json;
  // Finals: baseline 11 and 12, pse 14 and 15 (the last point of 10); paired difference 3 ± 0.
  EXPECT_NE(json.find("\"variant\": \"pse\", \"level\": 0, \"seeds\": 2, \"final_mean\": 14.5"), std::string::npos)
      << json;
  EXPECT_NE(json.find("\"final_minus_baseline_mean\": 3, \"final_minus_baseline_std\": 0"), std::string::npos) << json;
  // The baseline's seed-mean curve ends at its final mean 11.5, reached at its last point (10 000
  // steps) although seed 1 alone never gets there; pse's mean curve (0 … 14.5 over points 0 … 9)
  // passes 11.5 at point 8 (8/9 · 14.5 = 12.9 ≥ 11.5 > 7/9 · 14.5): 9000 steps, ratio 0.9.
  EXPECT_NE(json.find("\"variant\": \"baseline\", \"level\": 0, \"seeds\": 2, \"final_mean\": 11.5"),
            std::string::npos) << json;
  EXPECT_NE(json.find("\"steps_to_baseline_final\": 10000, \"steps_to_baseline_final_ratio\": 1,"),
            std::string::npos) << json;
  EXPECT_NE(json.find("\"steps_to_baseline_final\": 9000, \"steps_to_baseline_final_ratio\": 0.9,"),
            std::string::npos) << json;
}

}  // namespace
}  // namespace pse::tools
