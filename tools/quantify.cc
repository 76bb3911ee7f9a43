// pse quantify: the symmetry degree D of a task at a level (paper Eq. 3).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "rollout/policy_fit.h"
#include "rollout/rollout.h"
#include "rollout/symmetry_estimator.h"
#include "symmetry/copy_novelty.h"
#include "nn/torch_policy.h"
#include "sim/make_env.h"
#include "sim/task_specs.h"
#include "tools/commands.h"
#include "tools/weights_file.h"

namespace pse::tools {
namespace {

// Copies are measured on at most this many states of the batch (and fresh
// rows taken from as many): the cost is rows measured × batch rows.
constexpr int kNoveltyStates = 500;

// --copy-novelty: how new each element's copies are to one update's batch
// (symmetry/copy_novelty.h). Two batches of num_envs × rollout_steps from the
// policy, seeds apart; the second gives the fresh rows.
void PrintCopyNovelty(const rollout::QuantifyOptions& options, const proto::ExperimentConfig& config,
                      const nn::Policy& policy, bool json) {
  const int envs = static_cast<int>(config.env().num_envs()), steps = static_cast<int>(config.mappo().rollout_steps());
  rollout::RolloutCollector batch_envs(options.task, options.env, envs, options.seed * 1000003u);
  rollout::RolloutCollector fresh_envs(options.task, options.env, envs, options.seed * 1000003u + 7777777u);
  rollout::CheckPolicyFitsTask(policy.spec(), batch_envs.spec());
  std::mt19937_64 rng(options.seed);
  rollout::EpisodeStats unused;
  const rollout::RolloutBatch batch = batch_envs.Collect(policy, steps, rng, &unused);
  const rollout::RolloutBatch fresh = fresh_envs.Collect(policy, steps, rng, &unused);
  const sim::TaskSpec& spec = batch_envs.spec();
  const int states = batch.steps * batch.envs, stride = std::max(1, (states + kNoveltyStates - 1) / kNoveltyStates);
  std::printf("copy novelty over one batch (%d envs × %d steps × %d agents; copies of every %d-th state):\n", envs, steps,
              batch.agents, stride);
  std::string rows;
  for (const symmetry::GroupElement& g : symmetry::NonIdentityElements(options.dihedral, spec.num_agents)) {
    const symmetry::CopyNovelty n = symmetry::MeasureCopyNovelty(spec.obs_layout, batch.agents, batch.obs, fresh.obs, g, stride);
    std::printf("  %-11s copy/fresh %.3f (to the nearest batch row: copy %.4g, fresh %.4g; between rows %.4g); "
                "nearest in the copied state %.1f %%\n",
                g.Label().c_str(), n.ratio(), n.copy_distance, n.fresh_distance, n.spread, 100 * n.same_state_share);
    char ratio[32] = "null";  // JSON has no NaN: no scale to compare with.
    if (std::isfinite(n.ratio())) std::snprintf(ratio, sizeof(ratio), "%.6g", n.ratio());
    char row[256];
    std::snprintf(row, sizeof(row),
                  "%s{\"element\": \"%s\", \"ratio\": %s, \"copy_distance\": %.6g, \"fresh_distance\": %.6g, "
                  "\"spread\": %.6g, \"same_state_share\": %.6g}",
                  rows.empty() ? "" : ", ", g.Label().c_str(), ratio, n.copy_distance, n.fresh_distance, n.spread,
                  n.same_state_share);
    rows += row;
  }
  if (json) std::printf("{\"copy_novelty\": [%s]}\n", rows.c_str());
}

}  // namespace

int Quantify(const Args& args) {
  Flags flags("pse quantify",
              "Estimates the symmetry degree D (paper Eq. 3) of a task at a noise level from\n"
              "paired transformed rollouts: states from random-policy episodes, each stepped\n"
              "as (s, a) and as (g·s, g·a) for every non-identity element g (the three\n"
              "rotations; with --group d4 also the four reflections). D compares\n"
              "the state changes g·(s' − s) and s̄' − g·s with the twin replaying side A's\n"
              "noise draws carried through g (the default, what λ follows), or the next\n"
              "states with independent noise (Eq. 3 as the paper writes it, always printed\n"
              "as D_eq3). Prints D's mean, spread and value per rotation, every definition,\n"
              "the reward asymmetry ε, the transition asymmetry δ (Gaussian-kernel MMD) and\n"
              "the Proposition-1 bound. --policy takes the states and actions from a trained\n"
              "policy's own (sampled) episodes instead: D where that policy goes.");
  flags.String("config", "", "take task, level, wind, seed, horizon and D's definition from this config (flags given override it)")
      .String("task", "formation_change", "formation_change | navigation | predator_prey | wildlife")
      .Double("level", 0.0, "symmetry-breaking intensity")
      .Int("samples", 200, "states to evaluate (each against every non-identity element)")
      .String("group", "c4", "c4 (rotations) | d4 (rotations and reflections)")
      .Int("seed", 1, "random seed (states, actions, noise)")
      .Int("horizon", 1, "steps of each paired rollout (H)")
      .Double("wind", 0.0, "wind strength (0 = none)")
      .Int("grid-size", sim::EnvOptions{}.grid_size, "wildlife: cells per side (odd)")
      .String("slip", "replace", "wildlife: what a slip does: replace (+x instead of the chosen move) | drift (+x on top)")
      .Double("noise-bias", 1.0, "force-noise mean as a multiple of the level (0 = zero-mean noise)")
      .String("estimator", "state_change", "what D compares: state_change | next_state (Eq. 3 as written)")
      .String("twin-noise", "shared", "the twin's noise: shared (side A's draws carried through g) | independent")
      .String("policy", "", "weights file or checkpoint whose sampled actions make the states and actions (default: random)")
      .Bool("copy-novelty", "instead of D: how new each element's copies are to one update's batch of the policy's\n"
            "observations: copy / fresh distance to the batch (~1 as new as more data, ~0 the batch holds them) and\n"
            "fresh distance / the spread between rows (how much more data of either kind can add); needs --policy")
      .Bool("json", "end with one JSON line");
  if (!flags.Parse(args)) return 0;
  // Without --config, the defaults' (num_envs and rollout_steps for --copy-novelty).
  const proto::ExperimentConfig experiment =
      flags.GetString("config").empty() ? proto::ExperimentConfig() : config::LoadConfig(flags.GetString("config"));
  rollout::QuantifyOptions options;
  options.samples = static_cast<int>(flags.GetInt("samples"));
  if (!flags.GetString("config").empty()) {
    const int samples = options.samples;
    options = rollout::QuantifyOptionsFromConfig(experiment);
    options.samples = samples;
  } else {
    options.task = sim::ParseTaskName(flags.GetString("task"));
  }
  if (flags.WasSet("task")) options.task = sim::ParseTaskName(flags.GetString("task"));
  if (flags.WasSet("level") || flags.GetString("config").empty()) options.env.level = flags.GetDouble("level");
  if (flags.WasSet("wind") || flags.GetString("config").empty()) options.env.wind_strength = flags.GetDouble("wind");
  if (flags.WasSet("seed") || flags.GetString("config").empty()) {
    options.seed = static_cast<uint64_t>(flags.GetInt("seed"));
    // With a config the terrain is its env.terrain_seed, the run's world; without, the seed's.
    if (flags.GetString("config").empty()) options.env.terrain_seed = options.seed;
  }
  if (flags.WasSet("horizon") || flags.GetString("config").empty()) options.horizon = static_cast<int>(flags.GetInt("horizon"));
  if (flags.WasSet("group") || flags.GetString("config").empty()) {
    proto::SymmetryConfig::Group group;
    if (!proto::SymmetryConfig::Group_Parse(EnumFlagName(flags.GetString("group")), &group)) {
      throw Error("--group must be c4 or d4, not '" + flags.GetString("group") + "'");
    }
    options.dihedral = group == proto::SymmetryConfig::D4;
  }
  if (flags.WasSet("grid-size") || flags.GetString("config").empty()) options.env.grid_size = static_cast<int>(flags.GetInt("grid-size"));
  if (flags.WasSet("noise-bias") || flags.GetString("config").empty()) options.env.noise_bias = flags.GetDouble("noise-bias");
  if (flags.WasSet("slip") || flags.GetString("config").empty()) {
    proto::EnvConfig::Slip slip;
    if (!proto::EnvConfig::Slip_Parse(EnumFlagName(flags.GetString("slip")), &slip)) {
      throw Error("--slip must be replace or drift, not '" + flags.GetString("slip") + "'");
    }
    options.env.grid_slip = sim::GridSlipOf(slip);
  }
  if (flags.WasSet("estimator") || flags.GetString("config").empty()) {
    if (!proto::SymmetryConfig::Estimator_Parse(EnumFlagName(flags.GetString("estimator")), &options.degree.quantity)) {
      throw Error("--estimator must be state_change or next_state, not '" + flags.GetString("estimator") + "'");
    }
  }
  if (flags.WasSet("twin-noise") || flags.GetString("config").empty()) {
    if (!proto::SymmetryConfig::TwinNoise_Parse(EnumFlagName(flags.GetString("twin-noise")), &options.degree.noise)) {
      throw Error("--twin-noise must be shared or independent, not '" + flags.GetString("twin-noise") + "'");
    }
  }
  if (options.env.level < 0) throw Error("--level must be ≥ 0");
  if (options.samples < 1 || options.horizon < 1) throw Error("--samples and --horizon must be ≥ 1");
  std::unique_ptr<nn::Policy> policy;
  if (!flags.GetString("policy").empty()) {
    policy = nn::MakePolicy(ReadWeightsFile(flags.GetString("policy")));
    options.policy = policy.get();
  }
  if (flags.GetBool("copy-novelty")) {
    if (policy == nullptr) throw Error("--copy-novelty needs --policy: the batch is the policy's own rollouts");
    PrintCopyNovelty(options, experiment, *policy, flags.GetBool("json"));
    return 0;
  }
  const rollout::QuantifyResult r = rollout::Quantify(options);
  const std::string task = sim::TaskName(options.task);
  std::printf("%s level %g: D = %.6f ± %.6f (%s) over %zu samples × %zu elements (H = %d); D_eq3 = %.6f\n",
              task.c_str(), options.env.level, r.d.mean, r.d.std, r.definition.Name().c_str(), r.per_element[0].n,
              r.per_element.size(), options.horizon, r.d_eq3().mean);
  std::printf("  per element:");
  for (size_t k = 0; k < r.per_element.size(); ++k) std::printf(" %s %.6f", r.element_labels[k].c_str(), r.per_element[k].mean);
  std::printf("\n");
  std::printf("  by definition: next_state/independent (Eq. 3) %.6f, next_state/shared %.6f, "
              "state_change/independent %.6f, state_change/shared %.6f\n",
              r.d_eq3().mean, r.by_definition[proto::SymmetryConfig::NEXT_STATE][proto::SymmetryConfig::SHARED].mean,
              r.by_definition[proto::SymmetryConfig::STATE_CHANGE][proto::SymmetryConfig::INDEPENDENT].mean,
              r.by_definition[proto::SymmetryConfig::STATE_CHANGE][proto::SymmetryConfig::SHARED].mean);
  std::printf("  epsilon (reward asymmetry) %.6g, delta (MMD) %.6g, Proposition-1 bound (γ=0.99) %.6g\n", r.epsilon,
              r.delta, r.bound);
  if (flags.GetBool("json")) std::printf("%s\n", r.Json(task, options.env.level).c_str());
  return 0;
}

}  // namespace pse::tools
