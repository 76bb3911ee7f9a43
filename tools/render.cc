// pse render: a top-down PNG of one episode's trajectories.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/error.h"
#include "core/flags.h"
#include "sim/make_env.h"
#include "sim/tasks/formation_change.h"
#include "tools/canvas.h"
#include "tools/commands.h"

namespace pse::tools {
namespace {

Rgb AgentColor(int i) {
  static const Rgb kPalette[] = {{228, 26, 28},  {55, 126, 184}, {77, 175, 74},  {152, 78, 163},
                                 {255, 127, 0},  {166, 86, 40},  {247, 129, 191}, {0, 139, 139}};
  return kPalette[i % 8];
}

}  // namespace

int Render(const Args& args) {
  Flags flags("pse render",
              "Runs one episode and draws it from above: trajectories (one colour per robot,\n"
              "a dot at each start, a ring at each goal or landmark), obstacles, walls and,\n"
              "at level > 0 in formation change, the terrain as shading (darker = higher).\n"
              "Wildlife draws its grid, the drones' paths and the poacher's (black); a step\n"
              "across the torus' seam is left undrawn.");
  flags.String("task", "formation_change", "formation_change | navigation | predator_prey | wildlife")
      .Double("level", 0.0, "symmetry-breaking intensity")
      .Int("seed", 1, "episode seed")
      .String("policy", "scripted", "scripted (go to goal) | random")
      .Int("size", 640, "image width and height in pixels")
      .Int("grid-size", sim::EnvOptions{}.grid_size, "wildlife: cells per side")
      .String("out", "episode.png", "output PNG file");
  if (!flags.Parse(args)) return 0;
  sim::EnvOptions options;
  options.level = flags.GetDouble("level");
  options.terrain_seed = static_cast<uint64_t>(flags.GetInt("seed"));
  options.grid_size = static_cast<int>(flags.GetInt("grid-size"));
  const proto::Task task = sim::ParseTaskName(flags.GetString("task"));
  const std::string policy = flags.GetString("policy");
  if (policy != "scripted" && policy != "random") throw Error("--policy must be scripted or random");
  auto env = sim::MakeEnv(task, options);
  env->Reset(static_cast<uint64_t>(flags.GetInt("seed")));
  const sim::TaskSpec& spec = env->spec();

  std::vector<std::vector<Eigen::Vector2d>> paths(static_cast<size_t>(spec.num_robots));
  auto record = [&] {
    // Grid worlds have no bodies: their cells are the dynamic state.
    const Eigen::VectorXf cells = spec.grid_world ? env->DynamicState() : Eigen::VectorXf();
    for (int i = 0; i < spec.num_robots; ++i) {
      paths[static_cast<size_t>(i)].push_back(spec.grid_world ? Eigen::Vector2d(cells(2 * i), cells(2 * i + 1))
                                                              : env->world().Position2(i));
    }
  };
  const sim::TaskPoints goals = spec.grid_world ? sim::TaskPoints() : env->points();
  std::mt19937_64 rng(static_cast<uint64_t>(flags.GetInt("seed")));
  record();
  double team_return = 0;
  int steps = 0;
  for (; steps < env->episode_length(); ++steps) {
    const auto result = env->Step(policy == "scripted" ? env->ScriptedActions() : env->RandomActions(rng));
    team_return += result.info.team_reward;
    record();
    if (result.done) break;
  }

  const int size = static_cast<int>(flags.GetInt("size"));
  const double a = spec.arena_half_size + (spec.grid_world ? 0.5 : 0.0);  // Grids: the outer cells' edges.
  const double half = a * 1.15;
  auto px = [&](double x) { return (x + half) / (2 * half) * size; };
  auto py = [&](double y) { return (half - y) / (2 * half) * size; };
  const double scale = size / (2 * half);
  Canvas canvas(size, size, {250, 250, 250});
  if (task == proto::FORMATION_CHANGE && options.level > 0) {
    double lo = 1e9, hi = -1e9;
    for (int y = 0; y < size; y += 4)
      for (int x = 0; x < size; x += 4) {
        const double h = env->world().GroundHeight(-half + (x + 2) / scale, half - (y + 2) / scale);
        lo = std::min(lo, h);
        hi = std::max(hi, h);
      }
    for (int y = 0; y < size; y += 4)
      for (int x = 0; x < size; x += 4) {
        const double h = env->world().GroundHeight(-half + (x + 2) / scale, half - (y + 2) / scale);
        const auto shade = static_cast<uint8_t>(250 - 70 * (h - lo) / std::max(1e-9, hi - lo));
        canvas.Rect(x, y, x + 3, y + 3, {shade, shade, static_cast<uint8_t>(std::min(255, shade + 5))});
      }
  }
  for (int k = 1; spec.grid_world && k < spec.grid_size; ++k) {
    const double c = -a + k;
    canvas.Line(px(c), py(-a), px(c), py(a), {215, 215, 215}, 1);
    canvas.Line(px(-a), py(c), px(a), py(c), {215, 215, 215}, 1);
  }
  for (auto [x0, y0, x1, y1] : {std::array<double, 4>{-a, -a, a, -a}, {a, -a, a, a}, {a, a, -a, a}, {-a, a, -a, -a}}) {
    canvas.Line(px(x0), py(y0), px(x1), py(y1), {60, 60, 60}, 3);
  }
  if (task == proto::FORMATION_CHANGE) {
    const auto fc = sim::MakeTask(task);  // Held: obstacles() refers into it.
    for (const auto& o : static_cast<const sim::FormationChangeTask&>(*fc).obstacles()) {
      canvas.Rect(px(o.x() - 0.04), py(o.y() - 0.04), px(o.x() + 0.04), py(o.y() + 0.04), {90, 90, 90});
    }
  }
  for (int p = 0; p + 1 < goals.size(); p += 2) {  // Goals (formation change) or landmarks (navigation).
    const Rgb c = task == proto::FORMATION_CHANGE ? AgentColor(p / 2) : Rgb{40, 40, 40};
    canvas.Ring(px(goals(p)), py(goals(p + 1)), std::max(4.0, spec.robot_radius * scale * 0.6), c, 2);
  }
  for (int i = 0; i < spec.num_robots; ++i) {
    const auto& path = paths[static_cast<size_t>(i)];
    const Rgb c = i < spec.num_agents ? AgentColor(i) : Rgb{20, 20, 20};
    for (size_t k = 1; k < path.size(); ++k) {
      if (spec.grid_world && (path[k] - path[k - 1]).norm() > 1.5) continue;  // Wrapped around the torus.
      canvas.Line(px(path[k - 1].x()), py(path[k - 1].y()), px(path[k].x()), py(path[k].y()), c, 2);
    }
    canvas.Disc(px(path.front().x()), py(path.front().y()), std::max(3.0, spec.robot_radius * scale * (spec.grid_world ? 0.5 : 1.0)), c);
  }
  const std::string out = flags.GetString("out");
  canvas.WritePng(out);
  std::printf("%s level %g, %s policy: %d steps, team return %.2f -> %s\n", spec.name.c_str(), options.level,
              policy.c_str(), steps + (steps < env->episode_length() ? 1 : 0), team_return, out.c_str());
  return 0;
}

}  // namespace pse::tools
