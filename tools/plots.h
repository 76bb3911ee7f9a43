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
  std::vector<double> wall_s;  // Wall-clock seconds at each curve point (empty if unknown).
  // The train.csv row's iteration (MAPPO) or round (off-policy) at each point
  // (empty if unknown): what pairs seeds' points, whose steps per row differ
  // where episodes end early.
  std::vector<double> iteration;
  bool timed() const { return !curve.empty() && wall_s.size() == curve.size(); }
};

// Writes OUT/curves.png (one panel per level: mean ± sample sd over seeds per
// variant, against env steps), OUT/curves_wall.png (the same against the
// seeds' mean wall-clock seconds: equal wall time) and OUT/final_vs_level.png
// (final return against level per variant, error bars = sample sd over
// seeds), plus the .dat/.gp files behind them.
// Returns false (after saying why on stderr) if gnuplot is not available.
bool PlotGrid(const std::vector<GridRun>& runs, const std::string& out_dir, const std::string& title);

// Reads a train.csv: (env_steps, mean_return) per row that has both (and
// some episode ended before it: older files wrote a return of 0 before), and with
// `wall_s` the rows' wall_s (left empty if a row has none; a resumed run's
// clock, which restarts at 0, continues from the row before), with
// `iteration` their `iteration` column (left empty if a row has none). Columns are found by name in
// the header. Throws pse::Error if the file cannot be read.
Curve ReadCurve(const std::string& csv_path, std::vector<double>* wall_s = nullptr,
                std::vector<double>* iteration = nullptr);

}  // namespace pse::tools
