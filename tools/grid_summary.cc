#include "tools/grid_summary.h"

#include <map>
#include <optional>
#include <sstream>

#include "symmetry/degree.h"

namespace pse::tools {
namespace {

double Final(const Curve& c) { return c.empty() ? 0.0 : c.back().second; }

double Auc(const Curve& c) {
  double sum = 0;
  for (const auto& [steps, ret] : c) sum += ret;
  return c.empty() ? 0.0 : sum / static_cast<double>(c.size());
}

std::optional<double> StepsToReach(const Curve& c, double target) {
  for (const auto& [steps, ret] : c) {
    if (ret >= target) return steps;
  }
  return std::nullopt;
}

// Mean steps over seeds, or none if a seed never reaches the target.
std::optional<double> MeanSteps(const std::vector<const GridRun*>& runs, double target) {
  double sum = 0;
  for (const GridRun* r : runs) {
    const auto s = StepsToReach(r->curve, target);
    if (!s) return std::nullopt;
    sum += *s;
  }
  return runs.empty() ? std::nullopt : std::optional<double>(sum / static_cast<double>(runs.size()));
}

std::string Number(std::optional<double> v) {
  if (!v) return "null";
  std::ostringstream out;
  out.precision(8);
  out << *v;
  return out.str();
}

}  // namespace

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
      finals.push_back(Final(r->curve));
      aucs.push_back(Auc(r->curve));
    }
    const symmetry::MeanStd final_stats = symmetry::Summarize(finals);
    std::optional<double> diff_mean, diff_std, steps, ratio;
    const auto base = cells.find({level, baseline});
    if (base != cells.end()) {
      std::map<int, double> base_final;
      std::vector<double> base_finals;
      for (const GridRun* r : base->second) {
        base_final[r->seed] = Final(r->curve);
        base_finals.push_back(Final(r->curve));
      }
      std::vector<double> diffs;
      for (const GridRun* r : cell) {
        if (base_final.count(r->seed)) diffs.push_back(Final(r->curve) - base_final[r->seed]);
      }
      if (!diffs.empty()) {
        const symmetry::MeanStd d = symmetry::Summarize(diffs);
        diff_mean = d.mean;
        diff_std = d.std;
      }
      const double target = symmetry::Summarize(base_finals).mean;
      steps = MeanSteps(cell, target);
      const auto base_steps = MeanSteps(base->second, target);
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
