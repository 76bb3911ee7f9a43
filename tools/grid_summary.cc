#include "tools/grid_summary.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include "symmetry/degree.h"

namespace pse::tools {
namespace {

// Each curve point is the mean of the last 100 episodes, about one
// iteration's worth with 128 environments: a single point swings by ±10 on
// predator-prey. The final return and the crossing below are read from means
// over a window of the run's last (trailing) 10 % of points instead.
size_t Window(const Curve& c) { return std::max<size_t>(1, (c.size() + 9) / 10); }

double MeanOf(const Curve& c, size_t begin, size_t end) {
  double sum = 0;
  for (size_t i = begin; i < end; ++i) sum += c[i].second;
  return end > begin ? sum / static_cast<double>(end - begin) : 0.0;
}

double Auc(const Curve& c) { return MeanOf(c, 0, c.size()); }

// The cell's curve averaged over seeds.
Curve MeanCurve(const std::vector<const GridRun*>& runs) {
  Curve mean;
  for (const SeedPoint& p : SeedSummary(runs)) mean.emplace_back(p.steps, p.ret.mean);
  return mean;
}

std::string Number(std::optional<double> v) {
  if (!v) return "null";
  std::ostringstream out;
  out.precision(8);
  out << *v;
  return out.str();
}

}  // namespace

std::vector<SeedPoint> SeedSummary(const std::vector<const GridRun*>& runs) {
  std::vector<SeedPoint> out;
  if (runs.empty()) return out;
  size_t points = runs.front()->curve.size();
  for (const GridRun* r : runs) points = std::min(points, r->curve.size());
  std::vector<double> ys;
  for (size_t i = 0; i < points; ++i) {
    ys.clear();
    for (const GridRun* r : runs) ys.push_back(r->curve[i].second);
    out.push_back({runs.front()->curve[i].first, symmetry::Summarize(ys)});
  }
  return out;
}

double FinalReturn(const Curve& c) { return MeanOf(c, c.size() - std::min(c.size(), Window(c)), c.size()); }

std::optional<double> StepsToReach(const Curve& c, double target) {
  const size_t w = Window(c);
  for (size_t i = 0; i < c.size(); ++i) {
    if (MeanOf(c, i + 1 - std::min(i + 1, w), i + 1) >= target) return c[i].first;
  }
  return std::nullopt;
}

std::string GridSummaryJson(const std::vector<GridRun>& runs, const std::string& task, const std::string& baseline) {
  std::map<std::pair<double, std::string>, std::vector<const GridRun*>> cells;
  for (const GridRun& r : runs) cells[{r.level, r.variant}].push_back(&r);
  std::ostringstream out;
  out << "{\"task\": \"" << task << "\", \"baseline\": \"" << baseline << "\", \"cells\": [";
  const char* sep = "";
  for (const auto& [key, cell] : cells) {
    const auto& [level, variant] = key;
    std::vector<double> finals, aucs;
    for (const GridRun* r : cell) {
      finals.push_back(FinalReturn(r->curve));
      aucs.push_back(Auc(r->curve));
    }
    const symmetry::MeanStd final_stats = symmetry::Summarize(finals);
    std::optional<double> diff_mean, diff_std, steps, ratio;
    const auto base = cells.find({level, baseline});
    if (base != cells.end()) {
      std::map<int, double> base_final;
      std::vector<double> base_finals;
      for (const GridRun* r : base->second) {
        base_final[r->seed] = FinalReturn(r->curve);
        base_finals.push_back(FinalReturn(r->curve));
      }
      std::vector<double> diffs;
      for (const GridRun* r : cell) {
        if (base_final.count(r->seed)) diffs.push_back(FinalReturn(r->curve) - base_final[r->seed]);
      }
      if (!diffs.empty()) {
        const symmetry::MeanStd d = symmetry::Summarize(diffs);
        diff_mean = d.mean;
        diff_std = d.std;
      }
      const double target = symmetry::Summarize(base_finals).mean;
      // Read on the seed-mean curves, so the baseline reaches its own final
      // return by its last point at the latest (up to rounding, hence the slack).
      const double slack = 1e-9 * std::max(1.0, std::abs(target));
      steps = StepsToReach(MeanCurve(cell), target - slack);
      const auto base_steps = StepsToReach(MeanCurve(base->second), target - slack);
      if (steps && base_steps && *base_steps > 0) ratio = *steps / *base_steps;
    }
    out << sep << "{\"variant\": \"" << variant << "\", \"level\": " << level << ", \"seeds\": " << cell.size()
        << ", \"final_mean\": " << Number(final_stats.mean) << ", \"final_std\": " << Number(final_stats.std)
        << ", \"final_minus_baseline_mean\": " << Number(diff_mean)
        << ", \"final_minus_baseline_std\": " << Number(diff_std) << ", \"steps_to_baseline_final\": " << Number(steps)
        << ", \"steps_to_baseline_final_ratio\": " << Number(ratio)
        << ", \"auc\": " << Number(symmetry::Summarize(aucs).mean) << "}";
    sep = ", ";
  }
  out << "]}\n";
  return out.str();
}

}  // namespace pse::tools
