// Statistics over seeds as the results pages report them: the mean, the
// sample standard deviation (n − 1) and the 95 % interval of the mean
// (Student's t, n − 1 degrees of freedom). A claim reads the interval: with
// 3 or 5 seeds it is 4.3 or 2.8 standard errors wide on each side.
#pragma once

#include <string>
#include <vector>

namespace pse::tools {

struct SeedStats {
  double mean = 0;        // NaN for no values.
  double sd = 0;          // Sample standard deviation; NaN for fewer than 2 values.
  double half_width = 0;  // Of the 95 % interval of the mean; NaN for fewer than 2 values.
  int n = 0;
  double low() const { return mean - half_width; }
  double high() const { return mean + half_width; }
};

SeedStats SummariseSeeds(const std::vector<double>& values);

// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom
// (≥ 1; beyond the table's 30, 1.96 + 2.4 / dof).
double StudentT975(int dof);

// {"mean": …, "sd": …, "n": …, "ci95": [low, high]} (null where not finite).
std::string SeedStatsJson(const SeedStats& s);
// "m ± sd (sd, n = N; 95 % interval low … high)".
std::string SeedStatsText(const SeedStats& s);

}  // namespace pse::tools
