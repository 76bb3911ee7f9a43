// pse quantify: the symmetry degree D of a task at a level (paper Eq. 3).
#include <cstdio>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "quantifier/estimator.h"
#include "sim/make_env.h"
#include "tools/commands.h"

namespace pse::tools {

int Quantify(const Args& args) {
  Flags flags("pse quantify",
              "Estimates the symmetry degree D (paper Eq. 3) of a task at a noise level from\n"
              "paired transformed rollouts: states from random-policy episodes, each stepped\n"
              "as (s, a) and as (g·s, g·a) for the three non-identity rotations g, with\n"
              "independent noise on the two sides. Prints D's mean, spread and value per\n"
              "rotation, the reward asymmetry ε, the transition asymmetry δ (Gaussian-kernel\n"
              "MMD) and the Proposition-1 bound. H = 1 (the default) is Eq. 3 as written and\n"
              "separates the levels best; longer horizons saturate near D = 0.5.");
  flags.String("config", "", "take task, level, wind, seed and horizon from this config (flags given override it)")
      .String("task", "formation_change", "formation_change | navigation | predator_prey")
      .Double("level", 0.0, "symmetry-breaking intensity")
      .Int("samples", 200, "states to evaluate (each against 3 rotations)")
      .Int("seed", 1, "random seed (states, actions, noise)")
      .Int("horizon", 1, "steps of each paired rollout (H)")
      .Double("wind", 0.0, "wind strength (0 = none)")
      .Bool("json", "end with one JSON line");
  if (!flags.Parse(args)) return 0;
  quantifier::QuantifyOptions options;
  options.samples = static_cast<int>(flags.GetInt("samples"));
  if (!flags.GetString("config").empty()) {
    const proto::ExperimentConfig config = config::LoadConfig(flags.GetString("config"));
    options.task = config.task();
    options.env = sim::EnvOptionsFromConfig(config);
    options.seed = config.seed();
    options.horizon = static_cast<int>(config.symmetry().horizon());
    options.gamma = config.mappo().gamma();
  } else {
    options.task = sim::ParseTaskName(flags.GetString("task"));
  }
  if (flags.WasSet("task")) options.task = sim::ParseTaskName(flags.GetString("task"));
  if (flags.WasSet("level") || flags.GetString("config").empty()) options.env.level = flags.GetDouble("level");
  if (flags.WasSet("wind") || flags.GetString("config").empty()) options.env.wind_strength = flags.GetDouble("wind");
  if (flags.WasSet("seed") || flags.GetString("config").empty()) {
    options.seed = static_cast<uint64_t>(flags.GetInt("seed"));
    options.env.terrain_seed = options.seed;
  }
  if (flags.WasSet("horizon") || flags.GetString("config").empty()) options.horizon = static_cast<int>(flags.GetInt("horizon"));
  if (options.env.level < 0) throw Error("--level must be ≥ 0");
  if (options.samples < 1 || options.horizon < 1) throw Error("--samples and --horizon must be ≥ 1");
  const quantifier::QuantifyResult r = quantifier::Quantify(options);
  const std::string task = sim::TaskName(options.task);
  std::printf("%s level %g: D = %.6f ± %.6f over %zu samples × 3 rotations (H = %d)\n", task.c_str(),
              options.env.level, r.d.mean, r.d.std, r.per_rotation[0].n, options.horizon);
  std::printf("  per rotation: 90° %.6f, 180° %.6f, 270° %.6f\n", r.per_rotation[0].mean, r.per_rotation[1].mean,
              r.per_rotation[2].mean);
  std::printf("  epsilon (reward asymmetry) %.6g, delta (MMD) %.6g, Proposition-1 bound (γ=0.99) %.6g\n", r.epsilon,
              r.delta, r.bound);
  if (flags.GetBool("json")) std::printf("%s\n", r.Json(task, options.env.level).c_str());
  return 0;
}

}  // namespace pse::tools
