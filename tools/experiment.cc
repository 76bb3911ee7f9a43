// pse experiment: a grid of `pse train` runs (variants × levels × seeds), a
// summary, and the learning-curve and final-return-vs-level plots.
#include <algorithm>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <list>
#include <memory>
#include <sstream>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "core/process.h"
#include "learner/checkpoint/checkpoint_files.h"
#include "tools/commands.h"
#include "tools/grid_summary.h"
#include "tools/plots.h"

namespace pse::tools {
namespace {

struct Job {
  GridRun run;
  std::string dir;
};

}  // namespace

int Experiment(const Args& args) {
  Flags flags("pse experiment",
              "Runs `pse train` for every variant × level × seed (seeds F..F+N−1, F = --first-seed),\n"
              "--jobs at a time as child processes, each into OUT/VARIANT-lLEVEL-sSEED/. Then writes\n"
              "OUT/summary.csv (final mean return per run), OUT/summary.json (per level and variant:\n"
              "final return mean, sample sd and 95 % t-interval, the same for the difference to the\n"
              "baseline paired by seed, the env steps and the wall seconds to reach the baseline's\n"
              "final return and their ratios to the baseline's, area under the curve) and, with\n"
              "gnuplot, OUT/curves.png and OUT/curves_wall.png (mean ± sd over seeds against env steps\n"
              "and against wall seconds, one panel per level) and OUT/final_vs_level.png (the paper's\n"
              "Fig. 7 form). Wall times compare only between runs made under the same load: one grid,\n"
              "one --jobs. Say with --tuned-on which seeds the config's settings were chosen on, and\n"
              "report others.\n"
              "A run whose train.csv already reaches the step budget is reused, and one with a\n"
              "checkpoint resumes from it (QMIX and MADDPG runs start again, also when --steps\n"
              "grows: their replay is not in the checkpoint): an interrupted grid continues, and adding seeds or\n"
              "levels to a finished one trains only the new runs; one trained past the budget is read up to it.\n"
              "--replot reads the runs up to --steps (default: as far as the grid's longest run) and leaves\n"
              "out, naming them, runs short of that. \"Final\" is the mean return over a run's last 10 % of\n"
              "iterations (rows before any episode has ended have no return and are not points).");
  flags.String("config", "", "experiment config (required)")
      .String("variants", "baseline,se,pse", "comma-separated variants: baseline, se, pse, pse-d4, pse-in-place, config (the config's own variant and symmetry settings) (wildlife: mpn, eq-mpn, mpn-pse); the first is the one others are compared with unless 'baseline' is among them")
      .String("levels", "0,4,8", "comma-separated levels")
      .Int("seeds", 3, "seeds per cell")
      .Int("first-seed", 1, "the first seed: a cell runs seeds first-seed .. first-seed + seeds − 1")
      .String("tuned-on", "", "comma-separated seeds the config's settings were chosen on (recorded in summary.json)")
      .Int("steps", 0, "environment steps per run (0: the config's total_env_steps)")
      .Int("jobs", 1, "runs at a time")
      .Int("threads", 1, "LibTorch threads per run")
      .String("out", "runs/experiment", "output folder")
      .Bool("replot", "do not train: summarise and plot the runs already in OUT");
  if (!flags.Parse(args)) return 0;
  const std::string config_path = flags.GetString("config");
  if (config_path.empty()) throw Error("--config is required (see --help)");
  const proto::ExperimentConfig config = config::LoadConfig(config_path);  // Fail early on a bad config.
  const auto variants = ListFlagItems(flags.GetString("variants")), levels = ListFlagItems(flags.GetString("levels"));
  const int seeds = static_cast<int>(flags.GetInt("seeds")), jobs = static_cast<int>(flags.GetInt("jobs"));
  const int first_seed = static_cast<int>(flags.GetInt("first-seed"));
  if (variants.empty() || levels.empty() || seeds < 1 || jobs < 1) throw Error("empty grid (see --help)");
  if (first_seed < 0) throw Error("--first-seed must be ≥ 0");
  std::vector<int> tuned_on;
  for (const std::string& seed : ListFlagItems(flags.GetString("tuned-on"))) {
    try {
      tuned_on.push_back(std::stoi(seed));
    } catch (const std::exception&) {
      throw Error("--tuned-on takes seeds, not '" + seed + "'");
    }
  }
  const std::string out = flags.GetString("out");
  std::filesystem::create_directories(out);

  const uint64_t budget = flags.GetInt("steps") > 0 ? static_cast<uint64_t>(flags.GetInt("steps"))
                                                   : config.total_env_steps();
  std::deque<Job> pending;
  for (const auto& v : variants)
    for (const auto& l : levels)
      for (int s = first_seed; s < first_seed + seeds; ++s) {
        Job j;
        j.run.variant = v;
        j.run.level = std::stod(l);
        j.run.seed = s;
        j.dir = out + "/" + v + "-l" + l + "-s" + std::to_string(s);
        pending.push_back(j);
      }
  const size_t total = pending.size();
  std::printf("[experiment] %zu runs (%zu variants × %zu levels × %d seeds from %d), %d at a time -> %s\n", total,
              variants.size(), levels.size(), seeds, first_seed, jobs, out.c_str());
  std::fflush(stdout);
  std::list<std::pair<Job, std::unique_ptr<ChildProcess>>> running;
  std::vector<Job> finished;
  const std::string self = SelfExecutable();
  int failures = 0;
  const bool replot = flags.GetBool("replot");
  for (auto it = pending.begin(); it != pending.end();) {
    if (std::filesystem::exists(it->dir + "/train.csv")) it->run.curve = ReadCurve(it->dir + "/train.csv", &it->run.wall_s, &it->run.iteration);
    if (!replot && CutAtBudget(static_cast<double>(budget), &it->run)) {
      finished.push_back(*it);
      it = pending.erase(it);
    } else {
      ++it;
    }
  }
  if (replot) {
    // The budget the grid ran to: --steps, else its longest run's (the
    // config's may have changed since; a run within one of its own rows of
    // the longest finished too). Runs short of it are not summarised.
    const double steps = static_cast<double>(flags.GetInt("steps"));
    double longest = 0;
    for (const Job& j : pending) longest = std::max(longest, j.run.curve.empty() ? 0.0 : j.run.curve.back().first);
    std::vector<std::string> unfinished;
    for (Job& j : pending) {
      if (steps > 0 ? CutAtBudget(steps, &j.run) : ReachesLongest(j.run, longest)) {
        finished.push_back(j);
      } else {
        unfinished.push_back(j.dir + (j.run.curve.empty() ? " (no curve)" : " (" + std::to_string(static_cast<uint64_t>(j.run.curve.back().first)) + " steps)"));
      }
    }
    pending.clear();
    std::printf("[experiment] --replot: %zu runs at %.0f steps", finished.size(), steps > 0 ? steps : longest);
    if (!unfinished.empty()) {
      std::printf("; left out, short of it:");
      for (const std::string& u : unfinished) std::printf(" %s", u.c_str());
    }
    std::printf("\n");
    std::fflush(stdout);
    if (finished.empty()) throw Error("experiment --replot: no finished run in " + out + " to summarise");
  }
  if (!finished.empty() && !replot) {
    std::printf("[experiment] %zu runs already finished in %s: reused\n", finished.size(), out.c_str());
    std::fflush(stdout);
  }
  while (!pending.empty() || !running.empty()) {
    while (!pending.empty() && static_cast<int>(running.size()) < jobs) {
      Job j = pending.front();
      pending.pop_front();
      // An interrupted run continues from its newest checkpoint; an off-policy
      // one starts again, since its replay table is not in the checkpoint and
      // a resumed run would not be the one an uninterrupted run makes.
      bool resume = !learner::NewestCheckpoint(j.dir + "/checkpoints").empty();
      if (resume && config.algorithm() != proto::MAPPO) {
        std::printf("[experiment] restarting %s: a resumed %s run would start with an empty replay\n", j.dir.c_str(),
                    proto::Algorithm_Name(config.algorithm()).c_str());
        std::fflush(stdout);
        std::error_code error;
        std::filesystem::remove_all(j.dir, error);
        if (error) throw Error("experiment: cannot remove " + j.dir + " to restart it: " + error.message());
        resume = false;
      }
      std::vector<std::string> argv = {self, "train", "--config", config_path, "--variant", j.run.variant, "--level",
                                       std::to_string(j.run.level), "--seed", std::to_string(j.run.seed),
                                       resume ? "--resume" : "--out", j.dir, "--quiet", "--threads",
                                       std::to_string(flags.GetInt("threads"))};
      if (resume) std::printf("[experiment] resuming %s from its newest checkpoint\n", j.dir.c_str());
      std::fflush(stdout);
      if (flags.GetInt("steps") > 0) argv.insert(argv.end(), {"--steps", std::to_string(flags.GetInt("steps"))});
      std::filesystem::create_directories(j.dir);
      SpawnOptions spawn;
      spawn.stdout_file = j.dir + "/train.log";
      running.emplace_back(j, std::make_unique<ChildProcess>(argv, spawn));
    }
    for (auto it = running.begin(); it != running.end();) {
      auto code = it->second->Wait(std::chrono::milliseconds(100));
      if (!code) {
        ++it;
        continue;
      }
      Job j = it->first;
      it = running.erase(it);
      if (*code != 0) {
        ++failures;
        std::printf("[experiment] FAILED (exit %d): %s level %g seed %d, see %s/train.log\n", *code,
                    j.run.variant.c_str(), j.run.level, j.run.seed, j.dir.c_str());
        continue;
      }
      j.run.curve = ReadCurve(j.dir + "/train.csv", &j.run.wall_s, &j.run.iteration);
      CutAtBudget(static_cast<double>(budget), &j.run);  // A resumed run may have been trained past it.
      finished.push_back(j);
      std::printf("[experiment] %zu/%zu %s level %g seed %d: final return %.2f\n", finished.size(), total,
                  j.run.variant.c_str(), j.run.level, j.run.seed, FinalReturn(j.run.curve));
      std::fflush(stdout);
    }
  }
  std::ofstream summary(out + "/summary.csv");
  summary << "variant,level,seed,env_steps,final_return\n";
  std::vector<GridRun> runs;
  for (const auto& j : finished) {
    summary << j.run.variant << ',' << j.run.level << ',' << j.run.seed << ','
            << (j.run.curve.empty() ? 0 : j.run.curve.back().first) << ','
            << FinalReturn(j.run.curve) << '\n';
    runs.push_back(j.run);
  }
  summary.close();
  const bool has_baseline = std::find(variants.begin(), variants.end(), "baseline") != variants.end();
  std::ofstream(out + "/summary.json") << GridSummaryJson(runs, proto::Task_Name(config.task()),
                                                          has_baseline ? "baseline" : variants.front(), tuned_on);
  std::ostringstream title;
  title << proto::Task_Name(config.task()) << (config.algorithm() == proto::MAPPO ? "" : " " + proto::Algorithm_Name(config.algorithm()))
        << ", " << seeds << " seeds (" << first_seed << "–" << first_seed + seeds - 1 << ")";
  if (PlotGrid(runs, out, title.str())) {
    std::printf("[experiment] plots: %s/curves.png, final_vs_level.png%s\n", out.c_str(),
                std::filesystem::exists(out + "/curves_wall.png") ? ", curves_wall.png" : "");
  }
  std::printf("[experiment] summary: %s/summary.csv and summary.json (%d failed)\n", out.c_str(), failures);
  return failures == 0 ? 0 : 1;
}

}  // namespace pse::tools
