#include "tools/seed_stats.h"

#include <cmath>
#include <cstdio>
#include <limits>

namespace pse::tools {

double StudentT975(int dof) {
  static constexpr double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                      2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                      2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return std::numeric_limits<double>::quiet_NaN();
  return dof <= 30 ? kTable[dof - 1] : 1.96 + 2.4 / dof;  // The expansion's first term: 2.037 at 31, within 0.003.
}

SeedStats SummariseSeeds(const std::vector<double>& values) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  SeedStats s;
  s.n = static_cast<int>(values.size());
  s.sd = s.half_width = kNaN;
  if (s.n == 0) {
    s.mean = kNaN;
    return s;
  }
  for (double x : values) s.mean += x / s.n;
  if (s.n < 2) return s;
  double squares = 0;
  for (double x : values) squares += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(squares / (s.n - 1));
  s.half_width = StudentT975(s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n));
  return s;
}

std::string SeedStatsJson(const SeedStats& s) {
  auto number = [](double x) {
    if (!std::isfinite(x)) return std::string("null");
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.8g", x);
    return std::string(buf);
  };
  return "{\"mean\": " + number(s.mean) + ", \"sd\": " + number(s.sd) + ", \"n\": " + std::to_string(s.n) +
         ", \"ci95\": [" + number(s.low()) + ", " + number(s.high()) + "]}";
}

std::string SeedStatsText(const SeedStats& s) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%.3f ± %.3f (sd, n = %d; 95 %% interval %.3f … %.3f)", s.mean, s.sd, s.n, s.low(),
                s.high());
  return buf;
}

}  // namespace pse::tools
