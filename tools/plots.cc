#include "tools/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.h"
#include "tools/grid_summary.h"
#include "tools/status_csv.h"

namespace pse::tools {
namespace {

std::string Tag(const std::string& variant, double level) {
  std::ostringstream t;
  t << variant << "_l" << level;
  return t.str();
}

// One seed has no sd: drawn as a band of width 0.
double Finite(double x) { return std::isfinite(x) ? x : 0.0; }

}  // namespace

Curve ReadCurve(const std::string& path, std::vector<double>* wall_s, std::vector<double>* iteration) {
  if (!std::ifstream(path)) throw Error("cannot read " + path);
  Curve c;
  if (wall_s != nullptr) wall_s->clear();
  if (iteration != nullptr) iteration->clear();
  bool timed = wall_s != nullptr, numbered = true;
  double offset = 0, last_wall = 0;
  for (const StatusRow& row : ReadStatusCsv(path)) {
    const auto steps = row.find("env_steps"), ret = row.find("mean_return"), wall = row.find("wall_s");
    if (steps == row.end() || ret == row.end()) continue;  // A row without a return (the warm start's) or cut short.
    // Before any episode has ended there is no return; runs before
    // 2026-12-25 wrote 0 there (formation change's first 2–3 rows).
    if (const auto episodes = row.find("episodes"); episodes != row.end() && episodes->second == 0) continue;
    c.emplace_back(steps->second, ret->second);
    if (iteration != nullptr && numbered) {
      const auto it = row.find("iteration");
      numbered = it != row.end();
      if (numbered) iteration->push_back(it->second);
    }
    if (!timed) continue;
    if (wall == row.end()) {
      timed = false;
      wall_s->clear();
      continue;
    }
    // A resumed run's clock starts again at 0: its wall time continues from the last row before.
    if (wall->second + offset < last_wall) offset = last_wall;
    last_wall = wall->second + offset;
    wall_s->push_back(last_wall);
  }
  if (iteration != nullptr && !numbered) iteration->clear();
  return c;
}

bool PlotGrid(const std::vector<GridRun>& runs, const std::string& out, const std::string& title) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    std::fprintf(stderr, "experiment: gnuplot not found (Debian package gnuplot-nox); skipping the plots\n");
    return false;
  }
  if (runs.empty()) {
    std::fprintf(stderr, "experiment: no runs to plot\n");
    return false;
  }
  std::set<std::string> variants;
  std::set<double> levels;
  for (const auto& r : runs) {
    variants.insert(r.variant);
    levels.insert(r.level);
  }
  // Curves: mean ± sample sd over seeds, point by point (SeedSummary pairs them).
  std::ofstream finals(out + "/final_vs_level.dat");
  finals << "# variant level mean sd\n";
  for (const auto& v : variants) {
    for (double l : levels) {
      std::vector<const GridRun*> cell;
      for (const auto& r : runs) {
        if (r.variant == v && r.level == l && !r.curve.empty()) cell.push_back(&r);
      }
      if (cell.empty()) continue;
      std::ofstream dat(out + "/curve_" + Tag(v, l) + ".dat");
      dat << "# env_steps mean sd mean_wall_s\n";
      for (const SeedPoint& p : SeedSummary(cell)) {
        dat << p.steps << ' ' << p.ret.mean << ' ' << Finite(p.ret.sd) << ' ' << p.wall_s << '\n';
      }
      std::vector<double> last;
      for (const auto* r : cell) last.push_back(FinalReturn(r->curve));
      const SeedStats s = SummariseSeeds(last);
      finals << v << ' ' << l << ' ' << s.mean << ' ' << Finite(s.sd) << '\n';
    }
  }
  finals.close();
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  std::ofstream gp(out + "/plots.gp");
  // One panel per level; x is env steps (column 1) or the seeds' mean wall seconds (column 4).
  auto panels = [&](const std::string& png, const std::string& x, const std::string& xlabel) {
    gp << "set terminal pngcairo size " << 420 * levels.size() << ",360 font 'Sans,10'\n"
       << "set output '" << out << "/" << png << "'\n"
       << "set multiplot layout 1," << levels.size() << " title '" << title << "' noenhanced\n"
       << "set xlabel '" << xlabel << "'\nset ylabel 'mean episode return (last 100 episodes)'\n"
       << "set key bottom right\nset grid\n";
    for (double l : levels) {
      gp << "set title 'level " << l << "'\nplot ";
      int k = 0;
      for (const auto& v : variants) {
        const std::string file = out + "/curve_" + Tag(v, l) + ".dat";
        const char* c = colors[k % 4];
        gp << (k ? ", " : "") << "'" << file << "' using " << x << ":($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '"
           << c << "' notitle, '" << file << "' using " << x << ":2 with lines lw 2 lc rgb '" << c << "' title '" << v << "'";
        ++k;
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
  };
  panels("curves.png", "($1/1e6)", "environment steps (millions)");
  const bool timed = std::all_of(runs.begin(), runs.end(), [](const GridRun& r) { return r.timed(); });
  if (timed) panels("curves_wall.png", "4", "wall-clock seconds (mean over seeds)");
  gp << "set terminal pngcairo size 520,380 font 'Sans,10'\nset output '" << out << "/final_vs_level.png'\n"
     << "set title 'final return against symmetry-breaking level (mean ± sd over seeds)'\n"
     << "set xlabel 'level'\nset ylabel 'final mean episode return'\nset key bottom left\nset offsets 0.3,0.3,0,0\nplot ";
  int k = 0;
  for (const auto& v : variants) {
    gp << (k ? ", " : "") << "'< grep \"^" << v << " \" " << out << "/final_vs_level.dat' using 2:3:4 with yerrorlines lw 2 lc rgb '"
       << colors[k % 4] << "' title '" << v << "'";
    ++k;
  }
  gp << "\n";
  gp.close();
  const std::string cmd = "gnuplot '" + out + "/plots.gp' 2> '" + out + "/gnuplot.log'";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "experiment: gnuplot failed, see %s/gnuplot.log\n", out.c_str());
    return false;
  }
  return true;
}

}  // namespace pse::tools
