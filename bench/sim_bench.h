// The simulation benchmark: environment steps/s of each task with a random
// policy, against the raw Bullet stepping of the same bodies and sub-steps on
// the same trajectory, timed inside the same run (ratio = Bullet time / full
// time, ≤ 1), and how the formation-change step cost grows with the robots.
// Wildlife (grid worlds, no Bullet): steps with observations against a plain
// loop over the same grid updates without them (ratio = updates / full).
#pragma once

#include <string>
#include <vector>

namespace pse::bench {

struct SimBenchOptions {
  int steps = 2000;  // Per measurement.
  int rounds = 3;    // Interleaved raw/full rounds; the best of each counts.
  std::vector<double> levels = {0.0, 8.0};
};

struct SimBenchRow {
  std::string task;
  double level = 0;
  double steps_per_s = 0;      // Full environment steps.
  double raw_steps_per_s = 0;  // Bullet sub-steps only (wildlife: grid updates only).
  double ratio = 0;            // raw time / full time.
  bool grid_world = false;     // Wildlife: its ratio prices the observations, not the environment code.
};

struct ScalingRow {
  int robots = 0;
  double us_per_step = 0;
};

struct SimBenchResult {
  std::vector<SimBenchRow> rows;
  std::vector<ScalingRow> scaling;
  double worst_ratio() const;  // Over the Bullet tasks (target ≥ 0.8).
  std::string Json() const;
};

SimBenchResult RunSimBench(const SimBenchOptions& options);

}  // namespace pse::bench
