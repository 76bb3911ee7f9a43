// pse render: a top-down PNG of one episode's trajectories, by a scripted,
// random or trained policy, and a strip of frames showing where the robots
// were at evenly spaced steps.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "nn/torch_policy.h"
#include "rollout/policy_eval.h"
#include "sim/make_env.h"
#include "sim/tasks/formation_change.h"
#include "tools/canvas.h"
#include "tools/commands.h"
#include "tools/weights_file.h"

namespace pse::tools {
namespace {

Rgb AgentColor(int i) {
  static const Rgb kPalette[] = {{228, 26, 28},  {55, 126, 184}, {77, 175, 74},  {152, 78, 163},
                                 {255, 127, 0},  {166, 86, 40},  {247, 129, 191}, {0, 139, 139}};
  return kPalette[i % 8];
}

// What one episode did: every robot's position at every step, and the
// measures `pse eval` reports.
struct Episode {
  std::vector<std::vector<Eigen::Vector2d>> paths;  // [robot][step], step 0 = the reset.
  std::vector<int> risky_pairs;                     // Per step after the reset.
  sim::TaskPoints goals;
  double team_return = 0;
  bool success = false;
  int risky_steps = 0, contacts = 0;
  int steps() const { return static_cast<int>(risky_pairs.size()); }
};

using ActFn = std::function<Eigen::MatrixXf(const sim::Env&)>;

Episode RunEpisode(sim::Env& env, const ActFn& act) {
  const sim::TaskSpec& spec = env.spec();
  Episode episode;
  episode.paths.resize(static_cast<size_t>(spec.num_robots));
  auto record = [&] {
    // Grid worlds have no bodies: their cells are the dynamic state.
    const Eigen::VectorXf cells = spec.grid_world ? env.DynamicState() : Eigen::VectorXf();
    for (int i = 0; i < spec.num_robots; ++i) {
      episode.paths[static_cast<size_t>(i)].push_back(
          spec.grid_world ? Eigen::Vector2d(cells(2 * i), cells(2 * i + 1)) : env.world().Position2(i));
    }
  };
  episode.goals = spec.grid_world ? sim::TaskPoints() : env.points();
  record();
  for (bool done = false; !done;) {
    const sim::StepResult result = env.Step(act(env));
    episode.team_return += result.info.team_reward;
    episode.risky_pairs.push_back(result.info.risky_pairs);
    episode.risky_steps += result.info.risky_pairs > 0 ? 1 : 0;
    episode.contacts += result.info.collisions;
    record();
    done = result.done;
    episode.success = done && result.info.success;
  }
  return episode;
}

// Draws the arena and the episode up to step `upto` into the square panel of
// `size` pixels at (left, top); `robots_now` marks where each robot is then.
void DrawPanel(Canvas& canvas, int left, int top, int size, proto::Task task, const sim::Env& env,
               const Episode& episode, int upto, bool robots_now) {
  const sim::TaskSpec& spec = env.spec();
  const double a = spec.arena_half_size + (spec.grid_world ? 0.5 : 0.0);  // Grids: the outer cells' edges.
  const double half = a * 1.15;
  const double scale = size / (2 * half);
  auto px = [&](double x) { return left + (x + half) * scale; };
  auto py = [&](double y) { return top + (half - y) * scale; };
  canvas.Rect(left, top, left + size - 1, top + size - 1, {250, 250, 250});
  if (task == proto::FORMATION_CHANGE && env.options().level > 0) {  // Terrain: darker = higher.
    auto height = [&](int x, int y) { return env.world().GroundHeight(-half + (x + 2) / scale, half - (y + 2) / scale); };
    double lo = 1e9, hi = -1e9;
    for (int y = 0; y < size; y += 4)
      for (int x = 0; x < size; x += 4) lo = std::min(lo, height(x, y)), hi = std::max(hi, height(x, y));
    for (int y = 0; y < size; y += 4)
      for (int x = 0; x < size; x += 4) {
        const auto shade = static_cast<uint8_t>(250 - 70 * (height(x, y) - lo) / std::max(1e-9, hi - lo));
        canvas.Rect(left + x, top + y, left + x + 3, top + y + 3, {shade, shade, static_cast<uint8_t>(std::min(255, shade + 5))});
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
    sim::EnvOptions bare = env.options();
    bare.state_episode_progress = false;  // The bare task: obstacles() refers into it.
    const auto task_ptr = sim::MakeTask(task, bare);
    const auto& fc = static_cast<const sim::FormationChangeTask&>(*task_ptr);
    const double o_half = sim::FormationChangeTask::kObstacleHalf;
    for (const auto& o : fc.obstacles()) {
      canvas.Rect(px(o.x() - o_half), py(o.y() - o_half), px(o.x() + o_half), py(o.y() + o_half), {90, 90, 90});
    }
  }
  const auto& goals = episode.goals;
  for (int p = 0; p + 1 < goals.size(); p += 2) {  // Goals (formation change) or landmarks (navigation).
    const Rgb c = task == proto::FORMATION_CHANGE ? AgentColor(p / 2) : Rgb{40, 40, 40};
    canvas.Ring(px(goals(p)), py(goals(p + 1)), std::max(4.0, spec.robot_radius * scale * 0.6), c, 2);
  }
  const double robot_px = std::max(3.0, spec.robot_radius * scale * (spec.grid_world ? 0.5 : 1.0));
  for (int i = 0; i < spec.num_robots; ++i) {
    const auto& path = episode.paths[static_cast<size_t>(i)];
    const Rgb c = i < spec.num_agents ? AgentColor(i) : Rgb{20, 20, 20};
    const size_t last = std::min(path.size() - 1, static_cast<size_t>(upto));
    for (size_t k = 1; k <= last; ++k) {
      if (spec.grid_world && (path[k] - path[k - 1]).norm() > 1.5) continue;  // Wrapped around the torus.
      canvas.Line(px(path[k - 1].x()), py(path[k - 1].y()), px(path[k].x()), py(path[k].y()), c, 2);
    }
    if (robots_now) {
      canvas.Disc(px(path[last].x()), py(path[last].y()), robot_px, c);
    } else {
      canvas.Disc(px(path.front().x()), py(path.front().y()), robot_px, c);
    }
  }
  // A frame whose step had a risky pair gets a red border.
  const bool risky = robots_now && upto > 0 && upto <= episode.steps() && episode.risky_pairs[static_cast<size_t>(upto - 1)] > 0;
  if (risky) {
    for (int w = 0; w < 3; ++w) {
      canvas.Line(left + w, top + w, left + size - 1 - w, top + w, {220, 30, 30}, 1);
      canvas.Line(left + w, top + size - 1 - w, left + size - 1 - w, top + size - 1 - w, {220, 30, 30}, 1);
      canvas.Line(left + w, top + w, left + w, top + size - 1 - w, {220, 30, 30}, 1);
      canvas.Line(left + size - 1 - w, top + w, left + size - 1 - w, top + size - 1 - w, {220, 30, 30}, 1);
    }
  }
}

// "runs/x/episode.png" -> "runs/x/episode-frames.png".
std::string FramesPath(const std::string& out) {
  const size_t dot = out.rfind('.');
  const size_t slash = out.rfind('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_ext ? out.substr(0, dot) : out) + "-frames.png";
}

}  // namespace

int Render(const Args& args) {
  Flags flags("pse render [--weights FILE --config C] [--task T] [--out FILE.png]",
              "Runs one episode and draws it from above: trajectories (one colour per robot,\n"
              "a dot at each start, a ring at each goal or landmark), obstacles, walls and,\n"
              "at level > 0 in formation change, the terrain as shading (darker = higher).\n"
              "Wildlife draws its grid, the drones' paths and the poacher's (black); a step\n"
              "across the torus' seam is left undrawn. --weights drives a trained policy (its\n"
              "mode, as on a robot); --frames K also writes OUT-frames.png, K snapshots of the\n"
              "robots at evenly spaced steps (a red border: a step with a risky pair).");
  flags.String("task", "", "formation_change | navigation | predator_prey | wildlife (default: the config's)")
      .String("config", "", "take task, level, terrain and world fields from this config")
      .String("weights", "", "a weights file or checkpoint: its policy drives (default: --policy)")
      .Bool("stochastic", "with --weights: sample actions instead of the mode")
      .Double("level", -1, "symmetry-breaking intensity (default: the config's, else 0)")
      .Int("seed", 1, "episode seed")
      .Int("terrain-seed", -1, "terrain seed (default: the config's env.terrain_seed)")
      .String("policy", "scripted", "without --weights: scripted (go to goal) | random | roundabout (formation change by hand)")
      .Int("size", 640, "image width and height in pixels")
      .Int("frames", 0, "also write a strip of this many frames (0: none)")
      .Int("grid-size", 0, "wildlife: cells per side (default: the config's)")
      .String("out", "episode.png", "output PNG file");
  if (!flags.Parse(args)) return 0;
  const std::string config_path = flags.GetString("config");
  const proto::ExperimentConfig config = config_path.empty() ? proto::ExperimentConfig() : config::LoadConfig(config_path);
  sim::EnvOptions options = sim::EnvOptionsFromConfig(config);
  const std::string weights = flags.GetString("weights");
  const proto::Task task = !flags.GetString("task").empty() ? sim::ParseTaskName(flags.GetString("task"))
                           : !config_path.empty()         ? config.task()
                                                          : proto::FORMATION_CHANGE;
  if (flags.GetDouble("level") >= 0) options.level = flags.GetDouble("level");
  if (config_path.empty() && flags.GetDouble("level") < 0) options.level = 0;
  if (flags.GetInt("terrain-seed") >= 0) options.terrain_seed = static_cast<uint64_t>(flags.GetInt("terrain-seed"));
  options.formation_change.contact_ends_episode = false;  // Draw whole episodes, as pse eval measures them.
  if (flags.GetInt("grid-size") > 0) options.grid_size = static_cast<int>(flags.GetInt("grid-size"));
  if (!weights.empty() && flags.WasSet("policy")) throw Error("give --weights FILE or --policy, not both");
  const int size = static_cast<int>(flags.GetInt("size"));
  if (size < 64) throw Error("--size must be at least 64, got " + std::to_string(size));
  const int frames = static_cast<int>(flags.GetInt("frames"));
  if (frames < 0 || frames > 64) throw Error("--frames must be in [0, 64], got " + std::to_string(frames));
  const std::string policy_name = weights.empty() ? flags.GetString("policy") : "weights";
  if (policy_name != "scripted" && policy_name != "random" && policy_name != "weights" &&
      !(policy_name == "roundabout" && task == proto::FORMATION_CHANGE)) {
    throw Error("--policy must be scripted, random or (formation change) roundabout, or give --weights FILE");
  }
  std::unique_ptr<nn::Policy> policy;
  if (!weights.empty()) {
    const proto::WeightsSnapshot snapshot = ReadWeightsFile(weights);
    FitEnvToPolicy(task, snapshot.spec(), &options);
    policy = nn::MakePolicy(snapshot);
  }
  auto env = sim::MakeEnv(task, options);
  if (policy != nullptr) rollout::CheckPolicyFitsTask(policy->spec(), env->spec());
  env->Reset(static_cast<uint64_t>(flags.GetInt("seed")));
  std::mt19937_64 rng(static_cast<uint64_t>(flags.GetInt("seed")));
  const bool deterministic = !flags.GetBool("stochastic");
  Eigen::MatrixXf obs;
  const ActFn act = [&](const sim::Env& e) -> Eigen::MatrixXf {
    if (policy_name == "scripted") return e.ScriptedActions();
    if (policy_name == "roundabout") return e.DemonstrationActions();  // Formation change's.
    if (policy_name == "random") return e.RandomActions(rng);
    e.Observe(&obs);
    return policy->Act(obs, rng, deterministic).actions;
  };
  const Episode episode = RunEpisode(*env, act);

  Canvas canvas(size, size, {250, 250, 250});
  DrawPanel(canvas, 0, 0, size, task, *env, episode, episode.steps(), false);
  const std::string out = flags.GetString("out");
  canvas.WritePng(out);
  const sim::TaskSpec& spec = env->spec();
  std::printf("%s level %g, %s policy: %d steps, team return %.2f, %s", spec.name.c_str(), options.level,
              policy_name.c_str(), episode.steps(), episode.team_return, episode.success ? "solved" : "not solved");
  if (spec.risky_gap > 0) std::printf(", %d risky steps, %d contacts", episode.risky_steps, episode.contacts);
  std::printf(" -> %s\n", out.c_str());

  if (frames > 0) {
    const int panel = std::max(64, size / 2), gap = 4;
    Canvas strip(frames * panel + (frames - 1) * gap, panel, {255, 255, 255});
    for (int f = 0; f < frames; ++f) {
      const int step = frames == 1 ? episode.steps() : f * episode.steps() / (frames - 1);
      DrawPanel(strip, f * (panel + gap), 0, panel, task, *env, episode, step, true);
    }
    strip.WritePng(FramesPath(out));
    std::printf("%d frames (steps 0..%d) -> %s\n", frames, episode.steps(), FramesPath(out).c_str());
  }
  return 0;
}

}  // namespace pse::tools
