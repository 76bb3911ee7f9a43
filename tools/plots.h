// Learning-curve and Fig. 7-style plots of an experiment grid, drawn with
// gnuplot (Debian's gnuplot-nox) from data files written next to them.
#pragma once

#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace pse::tools {

// One run's learning curve: (env steps, mean return) per iteration.
using Curve = std::vector<std::pair<double, double>>;

struct GridRun {
  std::string variant;
  double level = 0;
  int seed = 0;
  Curve curve;
};

// Writes OUT/curves.png (one panel per level: mean ± std over seeds per
// variant) and OUT/final_vs_level.png (final return against level per
// variant, error bars = std over seeds), plus the .dat/.gp files behind them.
// Returns false (after saying why on stderr) if gnuplot is not available.
bool PlotGrid(const std::vector<GridRun>& runs, const std::string& out_dir, const std::string& title);

// Reads a train.csv: (env_steps, mean_return) per row.
Curve ReadCurve(const std::string& csv_path);

}  // namespace pse::tools
