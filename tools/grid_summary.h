// The numbers of an experiment grid that the README's science section reads:
// per task level and variant, the final return over seeds, the steps each
// variant needs to reach the baseline's final return, and the area under the
// learning curve. Pure function of the runs' curves.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tools/plots.h"
#include "tools/seed_stats.h"

namespace pse::tools {

// JSON object: {"task": …, "baseline": …, "seeds": [the seeds run],
// "tuned_on_seeds": [the seeds the config's settings were chosen on, as the
// caller says; [] if not said], "cells": [{"variant", "level", "seeds" (count),
// "seed_list", "final": {mean, sd, n, ci95}, "final_minus_baseline" (paired
// by seed, {mean, sd, n, ci95}), "final_minus" ({"<other variant>": the same
// against each other variant of the level}), "steps_to_baseline_final" (the first step at
// which the cell's seed-mean curve, trailing-averaged as in StepsToReach,
// reaches the baseline's final mean; null if it never does),
// "steps_to_baseline_final_ratio" (that against the baseline's own, which is
// at most its last step), "wall_to_baseline_final" and its ratio (the same
// crossing read in the seeds' mean wall-clock seconds at that point: equal
// wall time), "ahead_at_equal_wall" (the cell's seed-mean curve against the
// baseline's at equal wall seconds, both trailing-averaged over the same
// seconds, 10 % of the baseline's run, at the baseline's points from 20 % of
// its run (or the cell's first full window) to the earlier end: {from_s, to_s,
// points, share_ahead (margin > 0), min_margin}; null for the baseline,
// without a baseline or wall times, or with no point to compare),
// "final_wall_s" (mean over seeds of a run's last wall time),
// "auc" (mean return over the curve, per seed then averaged)}]}. sd is the
// sample standard deviation (n − 1), ci95 the t-interval of the mean
// (tools/seed_stats.h).
// "Final" is the mean of a run's last 10 % of curve points, and the steps to
// reach a return are read from the trailing mean over as many points: one
// noisy iteration decides neither. Differences pair runs by seed; seeds in
// only one cell are left out of them (their "n" says how many pairs). Levels without a `baseline` run get nulls
// for the baseline-relative fields.
// A cell's runs summarised point by point over seeds, at the iterations (or,
// for runs without them, the step counts) every run has a point at (a run's
// rows before any episode ended have no return, and a shorter run ends the
// summary): the mean steps, the mean wall-clock seconds (0 if a run has none)
// and the return's mean ± sample sd.
struct SeedPoint {
  double steps = 0;
  double wall_s = 0;
  SeedStats ret;
};
std::vector<SeedPoint> SeedSummary(const std::vector<const GridRun*>& runs);

// Cuts `run` where a run with a budget of `steps` would have stopped: after
// its first point at or past them (a reused run trained for more must not
// change a grid's "final"). Returns whether it got that far (false: an
// unfinished run, left as it was).
bool CutAtBudget(double steps, GridRun* run);

// Whether a run of a grid whose longest run ends at `longest_steps` finished:
// it ends there, or one more of its longest rows would take it past them
// (runs overshoot a budget by different amounts when their rows' steps differ).
bool ReachesLongest(const GridRun& run, double longest_steps);

// The mean of the curve's last 10 % of points (at least one; 0 if empty).
double FinalReturn(const Curve& curve);

// The first point at which the trailing mean over 10 % of the points reaches
// `target`, as an index and in steps; none if never. Only full windows count:
// a run's first points average the few episodes that have ended, and on
// wildlife those are the short ones, the traps (≈ 1.9 at the first iteration).
std::optional<size_t> PointToReach(const Curve& curve, double target);
std::optional<double> StepsToReach(const Curve& curve, double target);

std::string GridSummaryJson(const std::vector<GridRun>& runs, const std::string& task,
                            const std::string& baseline = "baseline", const std::vector<int>& tuned_on_seeds = {});

}  // namespace pse::tools
