// The numbers of an experiment grid that the README's science section reads:
// per task level and variant, the final return over seeds, the steps each
// variant needs to reach the baseline's final return, and the area under the
// learning curve. Pure function of the runs' curves.
#pragma once

#include <string>
#include <vector>

#include "tools/plots.h"

namespace pse::tools {

// JSON object: {"task": …, "baseline": "baseline", "cells": [{"variant", "level",
// "seeds", "final_mean", "final_std", "final_minus_baseline_mean",
// "final_minus_baseline_std" (paired by seed), "steps_to_baseline_final" (mean
// over seeds of the first step whose return reaches the baseline's final mean;
// null if a seed never does), "steps_to_baseline_final_ratio" (that against the
// baseline's own), "auc" (mean return over the curve, per seed then averaged)}]}.
// Levels without a `baseline` run get nulls for the baseline-relative fields.
std::string GridSummaryJson(const std::vector<GridRun>& runs, const std::string& task,
                            const std::string& baseline = "baseline");

}  // namespace pse::tools
