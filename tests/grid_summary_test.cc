// The experiment grid's numbers: final return, steps and wall seconds to
// reach the baseline's final return, the seed statistics (sample sd, t
// interval) and the summary JSON, on hand-made curves.
#include "tools/grid_summary.h"
#include "tools/plots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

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

TEST(GridSummary, AHighFirstPointDoesNotCountAsReachingAReturn) {
  // Wildlife's first iterations read ≈ 1.9 (only trapped, short episodes have ended), then drop.
  Curve c = Ramp(20, 0, 1.9);
  c[0].second = 1.9;
  // The window is 2 points: the first full one ends at point 1, (1.9 + 0.1) / 2 = 1.0.
  EXPECT_DOUBLE_EQ(*StepsToReach(c, 0.9), 2000);
  EXPECT_DOUBLE_EQ(*StepsToReach(c, 1.5), 17000);  // Then the ramp's own crossing: (1.5 + 1.6) / 2 at point 16.
}

TEST(SeedStats, SampleSdAndTheStudentInterval) {
  const SeedStats s = SummariseSeeds({1, 2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(2.5));  // n − 1 in the denominator, not n (√2 would be the population sd).
  EXPECT_NEAR(s.half_width, 2.776 * std::sqrt(2.5) / std::sqrt(5.0), 1e-12);
  EXPECT_DOUBLE_EQ(StudentT975(2), 4.303);
  EXPECT_NEAR(StudentT975(100), 1.984, 0.001);  // The table says 1.984.
  EXPECT_NEAR(StudentT975(31), 2.040, 0.003);
  const SeedStats one = SummariseSeeds({7});
  EXPECT_EQ(one.n, 1);
  EXPECT_TRUE(std::isnan(one.sd));  // One seed has no spread and no interval.
  EXPECT_EQ(SeedStatsJson(one), "{\"mean\": 7, \"sd\": null, \"n\": 1, \"ci95\": [null, null]}");
  EXPECT_EQ(SeedStatsJson(SummariseSeeds({})), "{\"mean\": null, \"sd\": null, \"n\": 0, \"ci95\": [null, null]}");
}

TEST(GridSummary, JsonPairsVariantsWithTheBaselineBySeed) {
  std::vector<GridRun> runs;
  auto walls = [](int points, double per_point) {
    std::vector<double> w;
    for (int i = 0; i < points; ++i) w.push_back(per_point * (i + 1));
    return w;
  };
  for (int seed : {3, 4}) {
    runs.push_back({"baseline", 0, seed, Ramp(10, 0, 8 + seed), walls(10, 2), {}});
    runs.push_back({"pse", 0, seed, Ramp(10, 0, 11 + seed), walls(10, 4), {}});  // Better per step, half as fast.
  }
  const std::string json = GridSummaryJson(runs, "NAVIGATION", "baseline", {1, 2});
  EXPECT_NE(json.find("\"task\": \"NAVIGATION\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"seeds\": [3, 4], \"tuned_on_seeds\": [1, 2]"), std::string::npos) << json;
  // Finals: baseline 11 and 12, pse 14 and 15 (the last point of 10); paired difference 3 ± 0.
  EXPECT_NE(json.find("\"variant\": \"pse\", \"level\": 0, \"seeds\": 2, \"seed_list\": [3, 4], "
                      "\"final\": {\"mean\": 14.5, \"sd\": 0.70710678, \"n\": 2, \"ci95\": [8.147, 20.853]}"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"final_minus_baseline\": {\"mean\": 3, \"sd\": 0, \"n\": 2, \"ci95\": [3, 3]}, "
                      "\"final_minus\": {\"baseline\": {\"mean\": 3,"),
            std::string::npos) << json;
  // The baseline against pse: the same pairs the other way round.
  EXPECT_NE(json.find("\"final_minus\": {\"pse\": {\"mean\": -3, \"sd\": 0, \"n\": 2"), std::string::npos) << json;
  // The baseline's seed-mean curve ends at its final mean 11.5, reached at its last point (10 000
  // steps, 20 s) although seed 3 alone never gets there; pse's mean curve (0 … 14.5 over points
  // 0 … 9) passes 11.5 at point 8 (8/9 · 14.5 = 12.9 ≥ 11.5 > 7/9 · 14.5): 9000 steps, ratio 0.9;
  // but at 4 s a point that is 36 s against 20: at equal wall time it is behind, ratio 1.8.
  EXPECT_NE(json.find("\"steps_to_baseline_final\": 10000, \"steps_to_baseline_final_ratio\": 1, "
                      "\"wall_to_baseline_final\": 20, \"wall_to_baseline_final_ratio\": 1, \"ahead_at_equal_wall\": null, "
                      "\"final_wall_s\": 20"),
            std::string::npos) << json;
  EXPECT_NE(json.find("\"steps_to_baseline_final\": 9000, \"steps_to_baseline_final_ratio\": 0.9, "
                      "\"wall_to_baseline_final\": 36, \"wall_to_baseline_final_ratio\": 1.8, "),
            std::string::npos) << json;
  // At equal wall time, from 20 % of the baseline's 20 s to its end: at t seconds the baseline's mean curve
  // reads 11.5·(t/2 − 1)/9 and pse's 14.5·(t/4 − 1)/9, so pse is behind at all 9 of the baseline's points
  // from 4 to 20 s, by (2.125·t + 3)/9 (5.06 at 20 s).
  EXPECT_NE(json.find("\"ahead_at_equal_wall\": {\"from_s\": 4, \"to_s\": 20, \"points\": 9, \"share_ahead\": 0, "
                      "\"min_margin\": -5.0555556}, \"final_wall_s\": 40"),
            std::string::npos) << json;
}

TEST(GridSummary, AFasterBetterVariantIsAheadAtEqualWallTime) {
  // pse: better per step and twice as fast. Compared from 4 s (20 % of the baseline's 20 s) to 10 s, where
  // pse's runs end, both averaged over 2 s (10 % of the baseline's run: two of pse's points, one of the
  // baseline's): at t pse reads 12·(t − 1.5)/9 against the baseline's 11.5·(t/2 − 1)/9, ahead by
  // (6.25·t − 6.5)/9, least at 4 s (2.06).
  std::vector<GridRun> runs;
  for (int seed : {3, 4}) {
    std::vector<double> slow, fast;
    for (int i = 0; i < 10; ++i) {
      slow.push_back(2.0 * (i + 1));
      fast.push_back(1.0 * (i + 1));
    }
    runs.push_back({"baseline", 0, seed, Ramp(10, 0, 8 + seed), slow, {}});
    runs.push_back({"pse", 0, seed, Ramp(10, 0, 12), fast, {}});
  }
  const std::string json = GridSummaryJson(runs, "NAVIGATION");
  EXPECT_NE(json.find("\"ahead_at_equal_wall\": {\"from_s\": 4, \"to_s\": 10, \"points\": 4, \"share_ahead\": 1, "
                      "\"min_margin\": 2.0555556}"),
            std::string::npos) << json;
}

// Two curves with the same return at the same wall second, one of them from
// half as many steps a second: at equal wall time they are level. Averaged
// over 10 % of each curve's points the slower one would lag twice as many
// seconds and read 4.5 behind; over the same 10 s it reads level, up to the
// half spacing of its coarser points (+0.5).
TEST(GridSummary, AtEqualWallTimeBothCurvesAreAveragedOverTheSameSeconds) {
  Curve base_curve, slow_curve;
  std::vector<double> base_wall, slow_wall;
  for (int i = 1; i <= 100; ++i) {
    base_curve.emplace_back(1000.0 * i, i);  // Return t at wall second t = i.
    base_wall.push_back(i);
    slow_curve.emplace_back(1000.0 * i, 2.0 * i);  // The same return at wall second 2i.
    slow_wall.push_back(2.0 * i);
  }
  const std::vector<GridRun> runs = {{"baseline", 0, 1, base_curve, base_wall, {}}, {"se", 0, 1, slow_curve, slow_wall, {}}};
  const std::string json = GridSummaryJson(runs, "NAVIGATION");
  // From 20 s (20 % of the baseline's 100) to 100 s: the baseline's 81 points, each mean t − 4.5 (10
  // points), the slower curve's t − 4 (5 points).
  EXPECT_NE(json.find("\"ahead_at_equal_wall\": {\"from_s\": 20, \"to_s\": 100, \"points\": 81, \"share_ahead\": 1, "
                      "\"min_margin\": 0.5}"),
            std::string::npos) << json;
}

TEST(GridSummary, RunsWithoutWallTimesHaveNoWallCrossing) {
  std::vector<GridRun> runs = {{"baseline", 0, 1, Ramp(10, 0, 10), {}, {}}, {"pse", 0, 1, Ramp(10, 0, 12), {}, {}}};
  const std::string json = GridSummaryJson(runs, "NAVIGATION");
  EXPECT_NE(json.find("\"tuned_on_seeds\": []"), std::string::npos) << json;
  EXPECT_NE(json.find("\"wall_to_baseline_final\": null, \"wall_to_baseline_final_ratio\": null, "
                      "\"ahead_at_equal_wall\": null"),
            std::string::npos) << json;
}

// A run's rows before any episode has ended have no return (ReadCurve skips
// them), so seeds of a cell can start at different steps: points pair by
// steps, not by index.
TEST(GridSummary, SeedSummaryPairsPointsByTheirSteps) {
  GridRun a{"baseline", 0, 1, Ramp(6, 0, 5), {1, 2, 3, 4, 5, 6}, {}};
  GridRun b{"baseline", 0, 2, Ramp(6, 10, 15), {1, 2, 3, 4, 5, 6}, {}};
  b.curve.erase(b.curve.begin(), b.curve.begin() + 2);  // Its first two rows had no return.
  b.wall_s.erase(b.wall_s.begin(), b.wall_s.begin() + 2);
  a.curve.pop_back();  // And a ends a point early.
  a.wall_s.pop_back();
  const std::vector<SeedPoint> points = SeedSummary({&a, &b});
  ASSERT_EQ(points.size(), 3u);  // Steps 3000, 4000, 5000: the ones both have.
  EXPECT_DOUBLE_EQ(points[0].steps, 3000);
  EXPECT_DOUBLE_EQ(points[0].ret.mean, (2 + 12) / 2.0);
  EXPECT_DOUBLE_EQ(points[0].wall_s, 3);
  EXPECT_DOUBLE_EQ(points[2].steps, 5000);
  EXPECT_DOUBLE_EQ(points[2].ret.mean, (4 + 14) / 2.0);
}

// ReadCurve's points are rows with a return: not the warm start's row, not
// rows before any episode ended (files before 2026-12-25 wrote 0 there).
TEST(GridSummary, ReadCurveSkipsRowsWithoutAReturn) {
  const std::string path = ::testing::TempDir() + "/grid_summary_read_curve.csv";
  std::ofstream(path) << "iteration,env_steps,episodes,mean_return,wall_s\n"
                      << "0,400,0,,1.5\n"        // Warm start: no return.
                      << "1,800,0,0,2\n"         // An older file: 0 before any episode.
                      << "2,1200,0,,2.5\n"       // This build: empty.
                      << "3,1600,4,-120.5,3\n"
                      << "4,2000,9,-110,3.5\n";
  std::vector<double> wall, iteration;
  const Curve c = ReadCurve(path, &wall, &iteration);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(iteration, (std::vector<double>{3, 4}));
  EXPECT_DOUBLE_EQ(c[0].first, 1600);
  EXPECT_DOUBLE_EQ(c[0].second, -120.5);
  EXPECT_EQ(wall, (std::vector<double>{3, 3.5}));
}

// Off-policy rounds step whole episodes, and where episodes end early seeds'
// rounds differ in steps: points pair by the row's iteration (round) then,
// at the seeds' mean steps.
TEST(GridSummary, SeedSummaryPairsPointsByIterationWhereTheRunsHaveThem) {
  GridRun a{"baseline", 0, 1, {{90, 1}, {200, 2}, {310, 3}}, {}, {1, 2, 3}};
  GridRun b{"baseline", 0, 2, {{210, 12}, {300, 13}}, {}, {2, 3}};  // Its first round ended no episode.
  const std::vector<SeedPoint> points = SeedSummary({&a, &b});
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points[0].steps, 205);
  EXPECT_DOUBLE_EQ(points[0].ret.mean, 7);
  EXPECT_DOUBLE_EQ(points[1].steps, 305);
  EXPECT_DOUBLE_EQ(points[1].ret.mean, 8);
}

// Replot without --steps: a run within one of its own rows of the longest
// finished (rows of 6,400 steps end at 500,800 where rows of 3,200 end at
// 502,400, both for a budget of 500,000); one a row short did not.
TEST(GridSummary, ARunWithinOneOfItsRowsOfTheLongestFinished) {
  GridRun longer{"baseline", 0, 1, {{499200, 1}, {502400, 1}}, {}, {}};
  GridRun coarser{"pse", 0, 1, {{494400, 1}, {500800, 1}}, {}, {}};
  GridRun short_run{"pse", 0, 2, {{489600, 1}, {496000, 1}}, {}, {}};
  EXPECT_TRUE(ReachesLongest(longer, 502400));
  EXPECT_TRUE(ReachesLongest(coarser, 502400));
  EXPECT_FALSE(ReachesLongest(short_run, 502400));
  EXPECT_FALSE(ReachesLongest(GridRun{}, 502400));
  // Off-policy rounds vary: a run whose last round was short still finished.
  GridRun short_last_round{"se", 0, 1, {{95000, 1}, {100400, 1}, {100999, 1}}, {}, {}};
  EXPECT_TRUE(ReachesLongest(short_last_round, 105400));
  GridRun one_point{"se", 0, 2, {{60000, 1}}, {}, {}};
  EXPECT_FALSE(ReachesLongest(one_point, 105400)) << "one point: finished only where the longest ends";
  EXPECT_TRUE(ReachesLongest(one_point, 60000));
}

// A reused run trained past the grid's budget is read up to where a run with
// that budget stops: its first point at or past it.
TEST(GridSummary, CutAtBudgetKeepsTheRunUpToItsFirstPointPastTheBudget) {
  GridRun run{"baseline", 0, 1, Ramp(10, 0, 9), {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, {}};
  EXPECT_TRUE(CutAtBudget(4500, &run));  // Points at 1000, …, 4000, then 5000 (the first ≥ 4500).
  ASSERT_EQ(run.curve.size(), 5u);
  EXPECT_DOUBLE_EQ(run.curve.back().first, 5000);
  EXPECT_EQ(run.wall_s.size(), 5u);
  EXPECT_DOUBLE_EQ(FinalReturn(run.curve), 4);  // Not 8.5, the longer run's final.
  EXPECT_TRUE(CutAtBudget(5000, &run));
  EXPECT_EQ(run.curve.size(), 5u);
  EXPECT_FALSE(CutAtBudget(6000, &run)) << "unfinished: short of the budget";
  EXPECT_EQ(run.curve.size(), 5u) << "left as it was";
  GridRun empty;
  EXPECT_FALSE(CutAtBudget(1, &empty));
}

}  // namespace
}  // namespace pse::tools
