// The numbers of an experiment grid that the README's science section reads:
// per task level and variant, the final return over seeds, the steps each
// variant needs to reach the baseline's final return, and the area under the
// learning curve. Pure function of the runs' curves.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "symmetry/degree.h"
#include "tools/plots.h"

namespace pse::tools {

// JSON object: {"task": …, "baseline": "baseline", "cells": [{"variant", "level",
// "seeds", "final_mean", "final_std", "final_minus_baseline_mean",
// "final_minus_baseline_std" (paired by seed), "steps_to_baseline_final" (the
// first step at which the cell's seed-mean curve, trailing-averaged as in
// StepsToReach, reaches the baseline's final mean; null if it never does),
// "steps_to_baseline_final_ratio" (that against the baseline's own, which is
// at most its last step), "auc" (mean return over the curve, per seed then
// averaged)}]}.
// "Final" is the mean of a run's last 10 % of curve points, and the steps to
// reach a return are read from the trailing mean over as many points: one
// noisy iteration decides neither. Levels without a `baseline` run get nulls
// for the baseline-relative fields.
// A cell's runs summarised point by point over seeds, up to the shortest run
// (every run of a cell has the same iterations): steps and mean ± std.
struct SeedPoint {
  double steps = 0;
  symmetry::MeanStd ret;
};
std::vector<SeedPoint> SeedSummary(const std::vector<const GridRun*>& runs);

// The mean of the curve's last 10 % of points (at least one; 0 if empty).
double FinalReturn(const Curve& curve);

// The first step at which the trailing mean over 10 % of the points (fewer
// at the start) reaches `target`; none if it never does.
std::optional<double> StepsToReach(const Curve& curve, double target);

std::string GridSummaryJson(const std::vector<GridRun>& runs, const std::string& task,
                            const std::string& baseline = "baseline");

}  // namespace pse::tools
