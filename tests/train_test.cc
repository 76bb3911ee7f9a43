// The synchronous trainer: it learns, and a resumed run equals an uninterrupted one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "core/config/config.h"
#include "core/error.h"
#include "learner/mappo/warm_start.h"
#include "sim/task_specs.h"
#include "train/train_log.h"
#include "train/trainer.h"
#include "tests/util/test_util.h"
#include "tools/status_csv.h"

namespace pse::train {
namespace {

// Every column but steps_per_s and wall_s (wall-clock time), found by the header's names.
std::vector<std::string> DeterministicColumns(const std::string& csv) {
  std::ifstream in(csv);
  std::vector<std::string> rows;
  std::vector<bool> keep;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (keep.empty()) {
      for (const std::string& name : cells) keep.push_back(name != "steps_per_s" && name != "wall_s");
    }
    std::string kept;
    for (size_t k = 0; k < cells.size(); ++k) {
      if (k < keep.size() && keep[k]) kept += (kept.empty() ? "" : ",") + cells[k];
    }
    rows.push_back(kept);
  }
  return rows;
}

proto::ExperimentConfig TinyConfig() {
  proto::ExperimentConfig c = config::LoadConfig(testing::SourcePath("configs/tiny.pbtxt"));
  return c;
}

TEST(TrainTest, ResumedRunEqualsAnUninterruptedOne) {
  const std::string dir = ::testing::TempDir() + "/resume";
  std::filesystem::remove_all(dir);
  auto d = FixedSymmetry(1.0);
  TrainOptions full;
  full.config = TinyConfig();
  full.config.set_total_env_steps(6 * 2 * 25);  // 6 iterations of 2 envs × 25 steps.
  full.config.mutable_services()->set_checkpoint_every(3);
  // The mode's measures resume too. Every 3 iterations, so that the first half's last (3), evaluated as
  // every run's last is, is one an uninterrupted run evaluates as well.
  full.config.mutable_eval()->set_every_iterations(3);
  full.config.mutable_eval()->set_episodes(2);
  full.out_dir = dir + "/full";
  full.quiet = true;
  full.threads = 1;
  Train(full, *d);

  TrainOptions first = full;
  first.out_dir = dir + "/split";
  first.config.set_total_env_steps(3 * 2 * 25);
  Train(first, *d);
  TrainOptions second = full;
  second.out_dir = dir + "/split";
  second.resume = true;
  const TrainSummary s = Train(second, *d);
  EXPECT_EQ(s.iterations, 6u);
  const auto a = DeterministicColumns(dir + "/full/train.csv");
  const auto b = DeterministicColumns(dir + "/split/train.csv");
  ASSERT_EQ(a.size(), 7u);  // Header + 6 iterations.
  EXPECT_EQ(a, b);
  // eval_return, eval_success, eval_risky: filled every third iteration, empty between.
  EXPECT_NE(a[0].find(",eval_return,eval_success,eval_risky"), std::string::npos) << a[0];
  for (size_t row = 1; row < a.size(); ++row) {
    // The last column kept, mean_return_per_agent, follows the three eval columns.
    const std::string before_last = a[row].substr(0, a[row].rfind(','));
    const bool evaluated = before_last.substr(before_last.size() - 3) != ",,,";
    EXPECT_EQ(evaluated, row % 3 == 0) << a[row];
  }
}

// A warm start's demonstrated steps count in the budget and come first; a
// resumed run does not imitate again and ends as an uninterrupted one.
TEST(TrainTest, AWarmStartCountsItsStepsAndAResumedRunDoesNotRepeatIt) {
  const std::string dir = ::testing::TempDir() + "/warm";
  std::filesystem::remove_all(dir);
  auto d = FixedSymmetry(1.0);
  TrainOptions full;
  full.config = TinyConfig();
  full.config.mutable_mappo()->mutable_warm_start()->set_iterations(3);  // 3 × 2 envs × 25 steps.
  full.config.mutable_mappo()->mutable_warm_start()->set_epochs(2);
  full.config.set_total_env_steps(3 * 50 + 4 * 50);
  full.config.mutable_services()->set_checkpoint_every(2);
  full.config.mutable_eval()->set_every_iterations(2);  // The first half's last (2), evaluated as a run's last is.
  full.out_dir = dir + "/full";
  full.quiet = true;
  const TrainSummary whole = Train(full, *d);
  EXPECT_EQ(whole.iterations, 4u);
  EXPECT_EQ(whole.env_steps, 350u);
  const auto a = DeterministicColumns(dir + "/full/train.csv");
  ASSERT_EQ(a.size(), 5u);
  EXPECT_EQ(a[1].substr(0, 6), "1,200,") << a[1];  // Iteration 1 after the 150 demonstrated steps.

  TrainOptions first = full;
  first.out_dir = dir + "/split";
  first.config.set_total_env_steps(3 * 50 + 2 * 50);
  Train(first, *d);
  TrainOptions second = full;
  second.out_dir = dir + "/split";
  second.resume = true;
  EXPECT_EQ(Train(second, *d).env_steps, 350u);
  EXPECT_EQ(a, DeterministicColumns(dir + "/split/train.csv"));

  TrainOptions cold = full;  // The same run without the warm start trains otherwise.
  cold.config.mutable_mappo()->clear_warm_start();
  cold.config.set_total_env_steps(4 * 50);
  cold.out_dir = dir + "/cold";
  Train(cold, *d);
  const auto c = DeterministicColumns(dir + "/cold/train.csv");
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[1].substr(0, 5), "1,50,") << c[1];
  EXPECT_NE(a[4].substr(a[4].find(',', 4)), c[4].substr(c[4].find(',', 4)));

  TrainOptions worlds = full;  // Demonstrations from two worlds' collectors, in turn: as many steps, other weights.
  worlds.config.mutable_mappo()->mutable_warm_start()->set_terrains(2);
  worlds.out_dir = dir + "/worlds";
  TrainOptions one_world = worlds;
  one_world.config.mutable_mappo()->mutable_warm_start()->set_terrains(1);
  one_world.out_dir = dir + "/one_world";
  EXPECT_EQ(Train(worlds, *d).env_steps, 350u);
  Train(one_world, *d);
  const auto w = DeterministicColumns(dir + "/worlds/train.csv"), o = DeterministicColumns(dir + "/one_world/train.csv");
  ASSERT_EQ(w.size(), 5u);
  EXPECT_EQ(w[1].substr(0, 6), "1,200,") << w[1];
  EXPECT_NE(w[4].substr(w[4].find(',', 4)), o[4].substr(o[4].find(',', 4))) << "the second world's demonstrations taught otherwise";

  TrainOptions imitation_only = full;  // A budget the warm start uses up: its weights are the run's.
  imitation_only.config.set_total_env_steps(3 * 50);
  imitation_only.out_dir = dir + "/imitation";
  const TrainSummary imitated = Train(imitation_only, *d);
  EXPECT_EQ(imitated.iterations, 0u);
  EXPECT_EQ(imitated.env_steps, 150u);
  const auto rows = tools::ReadStatusCsv(dir + "/imitation/train.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("iteration"), 0);
  EXPECT_EQ(rows[0].at("env_steps"), 150);
  EXPECT_EQ(rows[0].count("policy_loss"), 0u) << "no update, no update statistics";
  EXPECT_GE(rows[0].at("eval_success"), 0) << "the imitated weights' mode, measured";
  EXPECT_TRUE(std::filesystem::exists(dir + "/imitation/checkpoints/ckpt-00000000.pb"));
}

// warm_start.overlap_driven: the learner-driven batches after the first are
// stepped beside the learner, one imitation pass behind. As many steps and
// passes, reproducible, and other weights than stepping each in turn.
TEST(TrainTest, WarmStartCanStepTheLearnersBatchesBesideIt) {
  proto::ExperimentConfig config = TinyConfig();
  proto::WarmStartConfig& warm = *config.mutable_mappo()->mutable_warm_start();
  warm.set_iterations(4);
  warm.set_epochs(2);
  warm.set_learner_drives(0.75);  // One demonstrated batch, then three driven.
  auto run = [&](bool overlap) {
    warm.set_overlap_driven(overlap);
    learner::MappoLearner learner(config, sim::MakeTaskSpec(config.task(), sim::EnvOptionsFromConfig(config)));
    std::mt19937_64 rng(5);
    const learner::WarmStartSummary s = learner::WarmStart(config, learner, rng, {});
    EXPECT_EQ(s.iterations, 4u);
    EXPECT_EQ(s.learner_driven, 3u);
    EXPECT_EQ(s.env_steps, 4u * 50u);
    return learner.Snapshot().SerializeAsString();
  };
  const std::string overlapped = run(true);
  EXPECT_EQ(overlapped, run(true)) << "the same batches, whichever thread steps them";
  EXPECT_NE(overlapped, run(false)) << "driven by older weights, the batches differ";
}

// pse train's D follows its own rollouts as pse up's quantifier does: the
// PSE variant gets the online source, which starts at fallback_d and then
// reads the window its rollouts fill; D changes in train.csv with the policy.
TEST(TrainTest, PseFollowsDOnlineFromItsOwnRollouts) {
  proto::ExperimentConfig c = TinyConfig();
  c.set_level(8);  // Terrain: D below 1, and it moves with the states visited.
  c.mutable_symmetry()->set_fallback_d(0.5);
  std::unique_ptr<SymmetrySource> online = SymmetryFor(c, std::nullopt, 10);
  ASSERT_TRUE(online->wants_rollouts()) << online->Describe();
  EXPECT_EQ(online->D(), 0.5);  // Until the first rollout.
  EXPECT_TRUE(online->DPerElement().empty());
  EXPECT_FALSE(SymmetryFor(c, 0.7, 10)->wants_rollouts());
  EXPECT_EQ(SymmetryFor(c, 0.7, 10)->D(), 0.7);
  proto::ExperimentConfig once = c;
  once.mutable_symmetry()->set_train_samples_per_iteration(0);
  EXPECT_FALSE(SymmetryFor(once, std::nullopt, 10)->wants_rollouts());
  proto::ExperimentConfig baseline = c;
  baseline.set_variant(proto::BASELINE);
  EXPECT_EQ(SymmetryFor(baseline, std::nullopt, 10)->D(), 0.5);

  TrainOptions o;
  o.config = c;
  o.config.set_total_env_steps(4 * 2 * 25);
  o.config.mutable_eval()->set_every_iterations(0);
  o.out_dir = ::testing::TempDir() + "/online-d";
  std::filesystem::remove_all(o.out_dir);
  o.quiet = true;
  o.threads = 1;
  Train(o, *online);
  EXPECT_NE(online->D(), 0.5);
  EXPECT_EQ(online->DPerElement().size(), 3u);
  std::ifstream in(o.out_dir + "/train.csv");
  std::string line;
  std::getline(in, line);
  std::vector<double> d;
  for (; std::getline(in, line);) {
    std::stringstream row(line);
    std::string field;
    for (int k = 0; k <= 4; ++k) std::getline(row, field, ',');  // iteration … D.
    d.push_back(std::stod(field));
  }
  ASSERT_EQ(d.size(), 4u);
  // tiny has 2 environments: its first iteration measures 2 states, fewer than
  // symmetry.min_samples (4), so it trains with the fallback; from the second on, the measured D.
  ASSERT_EQ(c.env().num_envs(), 2u);
  ASSERT_EQ(c.symmetry().min_samples(), 4u);
  EXPECT_EQ(d.front(), 0.5);
  for (size_t i = 1; i < d.size(); ++i) {
    EXPECT_GT(d[i], 0.0);
    EXPECT_LE(d[i], 1.0);
    EXPECT_NE(d[i], 0.5) << "iteration " << i + 1;  // Measured, not the fallback.
  }
  EXPECT_NEAR(d.back(), online->D(), 1e-5);  // train.csv writes six digits.
}

// The online D resumes too: its window and sampling are in the checkpoint, so
// a resumed PSE run reads the same D, λ and everything after them.
TEST(TrainTest, AResumedRunFollowingDOnlineEqualsAnUninterruptedOne) {
  const std::string dir = ::testing::TempDir() + "/resume-online";
  std::filesystem::remove_all(dir);
  TrainOptions full;
  full.config = TinyConfig();
  full.config.set_level(4);  // D moves with the states visited, so a lost window would show.
  full.config.set_total_env_steps(6 * 2 * 25);
  full.config.mutable_services()->set_checkpoint_every(3);
  full.config.mutable_eval()->set_every_iterations(0);
  full.out_dir = dir + "/full";
  full.quiet = true;
  full.threads = 1;
  Train(full, *SymmetryFor(full.config, std::nullopt, 10));

  TrainOptions first = full;
  first.out_dir = dir + "/split";
  first.config.set_total_env_steps(3 * 2 * 25);
  Train(first, *SymmetryFor(first.config, std::nullopt, 10));
  TrainOptions second = full;
  second.out_dir = dir + "/split";
  second.resume = true;
  const std::unique_ptr<SymmetrySource> fresh = SymmetryFor(second.config, std::nullopt, 10);  // A new process's.
  Train(second, *fresh);
  const auto a = DeterministicColumns(dir + "/full/train.csv");
  const auto b = DeterministicColumns(dir + "/split/train.csv");
  ASSERT_EQ(a.size(), 7u);
  EXPECT_EQ(a, b);
}

// train.csv's and status.csv's return cells: nothing before an episode has
// ended (a 0 would read as navigation's best return), else the stream's %g.
TEST(TrainLogTest, ReturnCellIsEmptyWithoutEpisodes) {
  EXPECT_EQ(ReturnCell(std::nullopt), "");
  EXPECT_EQ(ReturnCell(WindowMean({})), "");
  EXPECT_EQ(ReturnCell(WindowMean({-12, -13})), "-12.5");
  EXPECT_EQ(ReturnCell(10.0, 4), "2.5");
  EXPECT_EQ(ReturnCell(-134.123456789), "-134.123");
  EXPECT_EQ(ReturnText(std::nullopt), "-- (no episode has ended)");
  EXPECT_EQ(ReturnText(-134.126), "-134.13");
}

// pse up's return column: the fleet's newest 100 episodes, however the
// actors share them, and an actor that restarts counts from 0 again.
TEST(FleetReturnWindowTest, AveragesTheNewestHundredEpisodesOfTheWholeFleet) {
  FleetReturnWindow w;
  EXPECT_FALSE(w.EndRow().has_value());  // No episode yet: no return (not 0, which reads as one).
  w.Observe("a", 0, 10, -100);  // 10 episodes of −10.
  w.Observe("b", 0, 30, -600);  // 30 of −20.
  EXPECT_DOUBLE_EQ(*w.EndRow(), -700.0 / 40);
  w.Observe("a", 0, 70, -100 + 60 * -1.0);  // 60 more of −1.
  w.Observe("b", 0, 30, -600);               // None new.
  EXPECT_DOUBLE_EQ(*w.EndRow(), (-700.0 - 60) / 100);  // Exactly 100: both rows.
  w.Observe("a", 0, 170, -160 + 100 * -2.0);  // 100 of −2: they alone cover the window.
  w.Observe("b", 0, 30, -600);
  EXPECT_DOUBLE_EQ(*w.EndRow(), -2.0);
  w.Observe("a", 0, 170, -360);
  w.Observe("b", 1, 40, -40);  // b restarted and has 40 episodes of −1 already: they count, its old 30 do not.
  EXPECT_DOUBLE_EQ(*w.EndRow(), (-200.0 - 40) / 140);
  EXPECT_DOUBLE_EQ(*w.EndRow(), (-200.0 - 40) / 140);  // A row without episodes (or scrapes) keeps the window.
  w.Observe("b", 1, 45, -45);  // a's scrape failed this row: b's 5 new episodes only.
  EXPECT_DOUBLE_EQ(*w.EndRow(), (-5.0 - 40 - 200) / 145);
  w.Observe("a", 0, 180, -370);  // a answers again: its 10 new since its last answer, −1 each, not a restart.
  w.Observe("b", 1, 45, -45);
  EXPECT_DOUBLE_EQ(*w.EndRow(), (-10.0 - 5 - 40 - 200) / 155);
}

TEST(TrainTest, ResumeWithoutACheckpointIsAClearError) {
  TrainOptions o;
  o.config = TinyConfig();
  o.out_dir = ::testing::TempDir() + "/empty-resume";
  std::filesystem::remove_all(o.out_dir);
  o.resume = true;
  o.quiet = true;
  auto d = FixedSymmetry(1.0);
  try {
    Train(o, *d);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pse::train

namespace pse::train {
namespace {

// Fidelity to MPE simple_spread: a uniformly random policy's team return.
// The reference's own environment gives −220.1 (seed 1) and −218.0 (seed 2)
// over 200 episodes and −219.1 over 4000 episodes of a point-mass re-run of
// its update. One episode's return spreads by ≈ 40, so 200 episodes read ±3
// by chance alone; 1000 episodes per seed resolve the ±3 window.
TEST(TrainTest, RandomNavigationReturnMatchesMpe) {
  proto::ExperimentConfig c = config::LoadConfig(testing::SourcePath("configs/navigation.pbtxt"));
  for (uint64_t seed : {1u, 2u}) {
    c.set_seed(seed);
    const double r = RandomPolicyReturn(c, 1000);
    std::printf("navigation: random policy, seed %llu: %.2f over 1000 episodes\n", static_cast<unsigned long long>(seed), r);
    EXPECT_NEAR(r, -219.0, 3.0) << "seed " << seed;
  }
}

// Trains a navigation config's baseline from seed 1 for `steps` and returns
// how far its return ends above a random policy's (200 episodes).
double MarginOverRandom(const std::string& config, uint64_t steps, const std::string& name) {
  TrainOptions o;
  o.config = config::LoadConfig(testing::SourcePath(config));
  o.config.set_variant(proto::BASELINE);
  o.config.set_total_env_steps(steps);
  o.config.set_seed(1);
  o.out_dir = ::testing::TempDir() + "/learn-" + name;
  std::filesystem::remove_all(o.out_dir);
  o.quiet = true;
  o.threads = 1;
  auto d = FixedSymmetry(1.0);
  const TrainSummary s = Train(o, *d);
  const double random = RandomPolicyReturn(o.config, 200);
  std::printf("%s: random policy %.1f, trained %.1f after %llu steps (%.0f s)\n", config.c_str(), random,
              s.mean_return.value_or(std::nan("")), static_cast<unsigned long long>(s.env_steps), s.seconds);
  return s.mean_return.value_or(-std::numeric_limits<double>::infinity()) - random;
}

// A small budget on navigation at level 0, fixed seed: the trained policy's
// return must beat a random policy's by a clear margin (team return, MPE scale).
// It read ≈ −140 against a random −222 (margin 82); with the input LayerNorm
// back on, −167 (margin 55), so the margin of 65 keeps that loss visible.
TEST(TrainTest, NavigationLearnsBeyondARandomPolicy) {
  EXPECT_GT(MarginOverRandom("configs/navigation.pbtxt", 300000, "fast"), 65.0);
}

// The reference MAPPO's own rollout shape (8 envs × 25 steps, 10 epochs, one
// minibatch): its return climbs to ≈ −181…−190 by 100k env steps. Before the
// MPE fidelity fixes ours stayed at random level there (≈ −216 against a
// random −226) while its entropy collapsed; this keeps that stall visible.
// The config (no input LayerNorm, t/T in the critic) read −171 (margin ≈ 51);
// the reference's exact inputs −192.5 (margin 30).
TEST(TrainTest, ReferenceRolloutShapeLearnsWithin100kSteps) {
  EXPECT_GT(MarginOverRandom("configs/navigation_reference.pbtxt", 100000, "reference"), 35.0);
}

TEST(TrainTest, QmixTrainsFromItsTableWritesItsColumnsAndResumes) {
  const std::string dir = ::testing::TempDir() + "/qmix";
  std::filesystem::remove_all(dir);
  auto d = FixedSymmetry(1.0);
  TrainOptions o;
  o.config = config::LoadConfig(testing::SourcePath("configs/tiny_qmix.pbtxt"));
  o.config.set_total_env_steps(10 * 2 * 25);  // 10 rounds of 2 envs × 1 episode.
  o.config.mutable_services()->set_checkpoint_every(5);
  o.out_dir = dir;
  o.quiet = true;
  const TrainSummary s = Train(o, *d);
  EXPECT_EQ(s.iterations, 10u);
  EXPECT_EQ(s.episodes, 20u);
  std::ifstream csv(dir + "/train.csv");
  std::string header, line, last;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("iteration,env_steps,episodes,mean_return,", 0), 0u) << "tools read these by position";
  EXPECT_NE(header.find("td_loss"), std::string::npos);
  auto cells = [](const std::string& row) {
    std::vector<std::string> out;
    std::istringstream in(row);
    for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
    return out;
  };
  const std::vector<std::string> names = cells(header);
  const size_t updates = std::find(names.begin(), names.end(), "updates") - names.begin();
  ASSERT_LT(updates, names.size());
  int rows = 0;
  while (std::getline(csv, line)) last = line, ++rows;
  EXPECT_EQ(rows, 10);
  // Updates begin once the table holds batch_episodes (4), after round 2: then one per episode.
  EXPECT_EQ(cells(last).at(updates), "18");
  o.resume = true;
  o.config.set_total_env_steps(12 * 2 * 25);
  EXPECT_EQ(Train(o, *d).iterations, 12u);
}

}  // namespace
}  // namespace pse::train
