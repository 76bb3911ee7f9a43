#include "tools/grid_summary.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>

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
Curve MeanCurve(const std::vector<SeedPoint>& points) {
  Curve mean;
  for (const SeedPoint& p : points) mean.emplace_back(p.steps, p.ret.mean);
  return mean;
}

std::string Number(std::optional<double> v) {
  if (!v || !std::isfinite(*v)) return "null";
  std::ostringstream out;
  out.precision(8);
  out << *v;
  return out.str();
}

std::string IntList(const std::vector<int>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

// Whether every run of a cell has its wall times (wall-time fields need all).
bool AllTimed(const std::vector<const GridRun*>& runs) {
  return std::all_of(runs.begin(), runs.end(), [](const GridRun* r) { return r->timed(); });
}

// Where a cell's seed-mean curve first reaches `target`: steps and, if every
// run has its wall times, the seeds' mean wall seconds there.
struct Crossing {
  std::optional<double> steps, wall_s;
};
Crossing Reach(const std::vector<const GridRun*>& cell, double target) {
  const std::vector<SeedPoint> points = SeedSummary(cell);
  Crossing c;
  const auto i = PointToReach(MeanCurve(points), target);
  if (!i) return c;
  c.steps = points[*i].steps;
  if (AllTimed(cell)) c.wall_s = points[*i].wall_s;
  return c;
}

// A's final return minus B's, paired by seed (seeds in only one are left out).
SeedStats PairedFinalDifference(const std::vector<const GridRun*>& a, const std::vector<const GridRun*>& b) {
  std::map<int, double> b_final;
  for (const GridRun* r : b) b_final[r->seed] = FinalReturn(r->curve);
  std::vector<double> diffs;
  for (const GridRun* r : a) {
    const auto it = b_final.find(r->seed);
    if (it != b_final.end()) diffs.push_back(FinalReturn(r->curve) - it->second);
  }
  return SummariseSeeds(diffs);
}

// A cell against the baseline at equal wall time. Both seed-mean curves are
// trailing-averaged over the same wall seconds, 10 % of the baseline's run (a
// window of 10 % of each curve's points, as for the crossings, would span
// twice the seconds on a variant half as fast and make it lag twice as far
// behind its own progress), and the cell's is read, linearly between its
// points, at each baseline point from 20 % of the baseline's run (its last
// mean wall time) to the earlier of the two ends.
struct EqualWall {
  double from_s = 0, to_s = 0;
  int points = 0, ahead = 0;
  double min_margin = 0;
};
std::optional<EqualWall> CompareAtEqualWall(const std::vector<const GridRun*>& cell,
                                            const std::vector<const GridRun*>& base) {
  if (!AllTimed(cell) || !AllTimed(base)) return std::nullopt;
  const std::vector<SeedPoint> base_points = SeedSummary(base);
  if (base_points.empty() || !(base_points.back().wall_s > 0)) return std::nullopt;
  const double window_s = 0.1 * base_points.back().wall_s;
  // (mean wall seconds, mean of the seed-mean return over the points in the
  // window (t − window_s, t]) at every point whose window starts at or after
  // the run's start (wall 0): full windows only.
  auto smoothed = [window_s](const std::vector<SeedPoint>& points) {
    const Curve mean = MeanCurve(points);
    std::vector<std::pair<double, double>> out;
    size_t first = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      while (points[first].wall_s <= points[i].wall_s - window_s) ++first;
      if (points[i].wall_s >= window_s) out.emplace_back(points[i].wall_s, MeanOf(mean, first, i + 1));
    }
    return out;
  };
  const auto c = smoothed(SeedSummary(cell)), b = smoothed(base_points);
  if (c.empty() || b.empty()) return std::nullopt;
  EqualWall e;
  e.from_s = std::max(0.2 * b.back().first, c.front().first);  // The cell's first full window may come later.
  e.to_s = std::min(b.back().first, c.back().first);
  size_t j = 0;
  for (const auto& [t, base_return] : b) {
    if (t < e.from_s || t > e.to_s) continue;
    while (j + 1 < c.size() && c[j + 1].first < t) ++j;
    const auto& [t0, r0] = c[j];
    const auto& [t1, r1] = c[std::min(j + 1, c.size() - 1)];
    const double at = t1 > t0 ? r0 + (r1 - r0) * (t - t0) / (t1 - t0) : r0;
    const double margin = at - base_return;
    e.min_margin = e.points == 0 ? margin : std::min(e.min_margin, margin);
    ++e.points;
    if (margin > 0) ++e.ahead;
  }
  if (e.points == 0) return std::nullopt;
  return e;
}

std::string EqualWallJson(const std::optional<EqualWall>& e) {
  if (!e) return "null";
  std::ostringstream out;
  out << "{\"from_s\": " << Number(e->from_s) << ", \"to_s\": " << Number(e->to_s) << ", \"points\": " << e->points
      << ", \"share_ahead\": " << Number(static_cast<double>(e->ahead) / e->points)
      << ", \"min_margin\": " << Number(e->min_margin) << "}";
  return out.str();
}

std::optional<double> Ratio(std::optional<double> a, std::optional<double> b) {
  if (a && b && *b > 0) return *a / *b;
  return std::nullopt;
}

}  // namespace

std::vector<SeedPoint> SeedSummary(const std::vector<const GridRun*>& runs) {
  std::vector<SeedPoint> out;
  if (runs.empty()) return out;
  // Seeds' points pair by their row's iteration where every run has one, else
  // by their steps: runs share their iterations, but not always their first
  // point (a row before any episode ended has no return) nor their last, and
  // an off-policy round's steps differ between seeds where episodes end early.
  const bool by_iteration = std::all_of(runs.begin(), runs.end(),
                                        [](const GridRun* r) { return r->iteration.size() == r->curve.size(); });
  std::vector<std::map<double, size_t>> at(runs.size());  // Per run: point index by its key.
  for (size_t k = 0; k < runs.size(); ++k) {
    for (size_t i = 0; i < runs[k]->curve.size(); ++i) {
      at[k].emplace(by_iteration ? runs[k]->iteration[i] : runs[k]->curve[i].first, i);
    }
  }
  std::vector<double> ys;
  for (const auto& [key, unused] : at.front()) {
    ys.clear();
    double steps = 0, wall = 0;
    const auto n = static_cast<double>(runs.size());
    for (size_t k = 0; k < runs.size(); ++k) {
      const auto it = at[k].find(key);
      if (it == at[k].end()) break;
      ys.push_back(runs[k]->curve[it->second].second);
      steps += runs[k]->curve[it->second].first / n;
      if (it->second < runs[k]->wall_s.size()) wall += runs[k]->wall_s[it->second] / n;
    }
    if (ys.size() == runs.size()) out.push_back({steps, wall, SummariseSeeds(ys)});
  }
  return out;
}

bool CutAtBudget(double steps, GridRun* run) {
  Curve& c = run->curve;
  const auto end = std::find_if(c.begin(), c.end(), [steps](const auto& point) { return point.first >= steps; });
  if (end == c.end()) return false;
  const auto kept = static_cast<size_t>(end - c.begin()) + 1;
  c.resize(kept);
  if (run->wall_s.size() > kept) run->wall_s.resize(kept);
  if (run->iteration.size() > kept) run->iteration.resize(kept);
  return true;
}

bool ReachesLongest(const GridRun& run, double longest_steps) {
  const Curve& c = run.curve;
  if (c.empty()) return false;
  double row = 0;  // Its longest row: off-policy rounds vary where episodes end early.
  for (size_t i = 1; i < c.size(); ++i) row = std::max(row, c[i].first - c[i - 1].first);
  return c.back().first >= longest_steps || c.back().first + row > longest_steps;
}

double FinalReturn(const Curve& c) { return MeanOf(c, c.size() - std::min(c.size(), Window(c)), c.size()); }

std::optional<size_t> PointToReach(const Curve& c, double target) {
  const size_t w = Window(c);
  for (size_t i = w - 1; i < c.size(); ++i) {
    if (MeanOf(c, i + 1 - w, i + 1) >= target) return i;
  }
  return std::nullopt;
}

std::optional<double> StepsToReach(const Curve& c, double target) {
  const auto i = PointToReach(c, target);
  if (!i) return std::nullopt;
  return c[*i].first;
}

std::string GridSummaryJson(const std::vector<GridRun>& runs, const std::string& task, const std::string& baseline,
                            const std::vector<int>& tuned_on_seeds) {
  std::map<std::pair<double, std::string>, std::vector<const GridRun*>> cells;
  std::set<int> all_seeds;
  for (const GridRun& r : runs) {
    cells[{r.level, r.variant}].push_back(&r);
    all_seeds.insert(r.seed);
  }
  std::ostringstream out;
  out << "{\"task\": \"" << task << "\", \"baseline\": \"" << baseline << "\", \"seeds\": "
      << IntList({all_seeds.begin(), all_seeds.end()}) << ", \"tuned_on_seeds\": " << IntList(tuned_on_seeds)
      << ", \"cells\": [";
  const char* sep = "";
  for (const auto& [key, cell] : cells) {
    const auto& [level, variant] = key;
    std::vector<double> finals, aucs, last_walls;
    std::vector<int> seeds;
    for (const GridRun* r : cell) {
      finals.push_back(FinalReturn(r->curve));
      aucs.push_back(Auc(r->curve));
      seeds.push_back(r->seed);
      if (r->timed()) last_walls.push_back(r->wall_s.back());
    }
    std::sort(seeds.begin(), seeds.end());
    SeedStats diff;
    Crossing crossing, base_crossing;
    std::optional<EqualWall> equal_wall;
    const auto base = cells.find({level, baseline});
    if (base != cells.end()) {
      if (variant != baseline) equal_wall = CompareAtEqualWall(cell, base->second);
      std::vector<double> base_finals;
      for (const GridRun* r : base->second) base_finals.push_back(FinalReturn(r->curve));
      diff = PairedFinalDifference(cell, base->second);
      const double target = SummariseSeeds(base_finals).mean;
      // Read on the seed-mean curves, so the baseline reaches its own final
      // return by its last point at the latest (up to rounding, hence the slack).
      const double slack = 1e-9 * std::max(1.0, std::abs(target));
      crossing = Reach(cell, target - slack);
      base_crossing = Reach(base->second, target - slack);
    }
    const bool has_base = base != cells.end() && diff.n > 0;
    // Against every other variant of the level, so that any two can be compared.
    std::string versus;
    for (const auto& [other_key, other] : cells) {
      if (other_key.first != level || other_key.second == variant) continue;
      const SeedStats d = PairedFinalDifference(cell, other);
      if (d.n == 0) continue;
      versus += (versus.empty() ? "" : ", ") + ("\"" + other_key.second + "\": ") + SeedStatsJson(d);
    }
    out << sep << "{\"variant\": \"" << variant << "\", \"level\": " << level << ", \"seeds\": " << cell.size()
        << ", \"seed_list\": " << IntList(seeds) << ", \"final\": " << SeedStatsJson(SummariseSeeds(finals))
        << ", \"final_minus_baseline\": " << (has_base ? SeedStatsJson(diff) : "null")
        << ", \"final_minus\": {" << versus << "}"
        << ", \"steps_to_baseline_final\": " << Number(crossing.steps)
        << ", \"steps_to_baseline_final_ratio\": " << Number(Ratio(crossing.steps, base_crossing.steps))
        << ", \"wall_to_baseline_final\": " << Number(crossing.wall_s)
        << ", \"wall_to_baseline_final_ratio\": " << Number(Ratio(crossing.wall_s, base_crossing.wall_s))
        << ", \"ahead_at_equal_wall\": " << EqualWallJson(equal_wall) << ", \"final_wall_s\": "
        << Number(last_walls.size() == cell.size() ? std::optional<double>(SummariseSeeds(last_walls).mean) : std::nullopt)
        << ", \"auc\": " << Number(SummariseSeeds(aucs).mean) << "}";
    sep = ", ";
  }
  out << "]}\n";
  return out.str();
}

}  // namespace pse::tools
