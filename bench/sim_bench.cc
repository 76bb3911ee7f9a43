#include "bench/sim_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>

#include "sim/make_env.h"
#include "sim/tasks/formation_change.h"
#include "sim/tasks/wildlife.h"

namespace pse::bench {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

// Full environment steps with a random policy (actions drawn beforehand, so
// the random number generation is not timed), resetting on episode end. The
// world's profiler sums the time inside Bullet's sub-steps of these very steps:
// that is the raw-physics baseline.
double TimeFull(sim::Env& env, const std::vector<Eigen::MatrixXf>& actions) {
  env.Reset(1);
  const auto start = Clock::now();
  for (const auto& a : actions) {
    if (env.Step(a).done) env.Reset(2);
  }
  return Seconds(start);
}

// Bullet sub-steps of bodies left at their reset positions (no forces, few
// contacts): printed for reference only.
double TimeRaw(sim::Env& env, int steps) {
  env.Reset(1);
  const auto start = Clock::now();
  for (int s = 0; s < steps; ++s) env.StepPhysicsOnly();
  return Seconds(start);
}

// Wildlife: full steps with every drone's observation drawn (the images are
// what a policy needs), against a plain loop over the same grid updates on
// the same draws and actions without observations. Both reset with the
// same seeds at the same steps, so they walk the same trajectory.
struct GridTimes {
  double full = 0, updates = 0;
};
GridTimes TimeWildlife(const sim::EnvOptions& options, const std::vector<Eigen::MatrixXf>& actions) {
  GridTimes t;
  auto env = sim::MakeEnv(proto::WILDLIFE, options);
  Eigen::MatrixXf obs;
  uint64_t episode = 1;
  env->Reset(episode);
  auto start = Clock::now();
  for (const auto& a : actions) {
    if (env->Step(a).done) env->Reset(++episode);
    env->Observe(&obs);
  }
  t.full = Seconds(start);

  const sim::WildlifeTask task(options.grid_size);
  sim::World unused(sim::WorldOptions{});
  sim::TaskPoints points;
  std::mt19937_64 rng;
  Eigen::VectorXf rewards;
  sim::StepInfo info;
  episode = 1;
  rng.seed(episode);
  task.Reset(unused, points, rng);
  int step = 0;
  start = Clock::now();
  for (const auto& a : actions) {
    const bool trapped = task.GridStep(points, a, options.level, rng, nullptr, &rewards, &info);
    if (trapped || ++step >= task.spec().episode_length) {
      rng.seed(++episode);
      task.Reset(unused, points, rng);
      step = 0;
    }
  }
  t.updates = Seconds(start);
  return t;
}

}  // namespace

double SimBenchResult::worst_ratio() const {
  double worst = std::numeric_limits<double>::infinity();
  for (const auto& r : rows)
    if (!r.grid_world) worst = std::min(worst, r.ratio);
  return std::isinf(worst) ? 0 : worst;
}

std::string SimBenchResult::Json() const {
  std::ostringstream out;
  out.precision(5);
  out << "{\"bench\": \"sim\", \"tasks\": [";
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    out << (i ? ", " : "") << "{\"task\": \"" << r.task << "\", \"level\": " << r.level
        << ", \"steps_per_s\": " << r.steps_per_s << ", \"raw_steps_per_s\": " << r.raw_steps_per_s
        << ", \"ratio\": " << r.ratio << "}";
  }
  out << "], \"formation_change_scaling\": [";
  for (size_t i = 0; i < scaling.size(); ++i) {
    out << (i ? ", " : "") << "{\"robots\": " << scaling[i].robots << ", \"us_per_step\": " << scaling[i].us_per_step << "}";
  }
  out << "], \"worst_ratio\": " << worst_ratio() << "}";
  return out.str();
}

SimBenchResult RunSimBench(const SimBenchOptions& options) {
  SimBenchResult result;
  std::mt19937_64 rng(7);
  for (proto::Task task : {proto::FORMATION_CHANGE, proto::NAVIGATION, proto::PREDATOR_PREY}) {
    for (double level : options.levels) {
      sim::EnvOptions env_options;
      env_options.level = level;
      auto env = sim::MakeEnv(task, env_options);
      std::vector<Eigen::MatrixXf> actions;
      for (int s = 0; s < options.steps; ++s) actions.push_back(env->RandomActions(rng));
      double full = std::numeric_limits<double>::infinity(), raw = full;
      env->mutable_world().set_profiling(true);
      for (int r = 0; r < options.rounds; ++r) {
        env->mutable_world().reset_physics_seconds();
        const double t = TimeFull(*env, actions);
        if (t < full) {
          full = t;
          raw = env->mutable_world().physics_seconds();
        }
      }
      const double idle = TimeRaw(*env, options.steps);  // For reference: Bullet with no forces.
      SimBenchRow row{sim::TaskName(task), level, options.steps / full, options.steps / raw, raw / full};
      std::printf("  %-17s level %-3g %8.0f env steps/s, Bullet alone %8.0f steps/s, ratio %.3f (idle bodies: %.0f/s)\n",
                  row.task.c_str(), level, row.steps_per_s, row.raw_steps_per_s, row.ratio, options.steps / idle);
      std::fflush(stdout);
      result.rows.push_back(row);
    }
  }
  for (int grid : {5, 7}) {
    for (double level : options.levels) {
      sim::EnvOptions env_options;
      env_options.level = level;
      env_options.grid_size = grid;
      std::vector<Eigen::MatrixXf> actions;
      const auto env = sim::MakeEnv(proto::WILDLIFE, env_options);
      for (int s = 0; s < 10 * options.steps; ++s) actions.push_back(env->RandomActions(rng));  // Steps are cheap.
      GridTimes best{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
      for (int r = 0; r < options.rounds; ++r) {
        const GridTimes t = TimeWildlife(env_options, actions);
        best.full = std::min(best.full, t.full);
        best.updates = std::min(best.updates, t.updates);
      }
      const double n = static_cast<double>(actions.size());
      SimBenchRow row{"wildlife_" + std::to_string(grid) + "x" + std::to_string(grid), level, n / best.full,
                      n / best.updates, best.updates / best.full, /*grid_world=*/true};
      std::printf("  %-17s level %-3g %8.0f env steps/s with observations, grid updates alone %8.0f steps/s, ratio %.3f\n",
                  row.task.c_str(), level, row.steps_per_s, row.raw_steps_per_s, row.ratio);
      std::fflush(stdout);
      result.rows.push_back(row);
    }
  }
  for (int robots : {8, 16, 32}) {
    auto task = std::make_shared<sim::FormationChangeTask>(robots);
    sim::Env env(task, sim::EnvOptions{});
    std::vector<Eigen::MatrixXf> actions;
    for (int s = 0; s < options.steps / 4; ++s) actions.push_back(env.RandomActions(rng));
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r < options.rounds; ++r) best = std::min(best, TimeFull(env, actions));
    result.scaling.push_back({robots, 1e6 * best / double(actions.size())});
    std::printf("  formation_change with %2d robots: %8.1f us per step (%.2f us per robot)\n", robots,
                result.scaling.back().us_per_step, result.scaling.back().us_per_step / robots);
  }
  return result;
}

}  // namespace pse::bench
