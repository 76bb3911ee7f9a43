#include "rollout/policy_eval.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "sim/make_env.h"

namespace pse::rollout {

void CheckPolicyFitsTask(const proto::ModelSpec& policy, const sim::TaskSpec& task) {
  const bool discrete = task.action.num_actions > 0;
  const int action_size = discrete ? task.action.num_actions : task.action.dim;
  auto fail = [&](const std::string& what, uint32_t got, int want) {
    throw Error("the weights are for " + what + " " + std::to_string(got) + ", task " + task.name + " has " +
                std::to_string(want));
  };
  if (static_cast<int>(policy.obs_dim()) != task.obs_dim) fail("observations of size", policy.obs_dim(), task.obs_dim);
  if (policy.has_obs_slots() && policy.obs_slots() != task.obs_layout.Signature()) {
    throw Error("the weights were trained on observations laid out as " + policy.obs_slots() + ", task " + task.name +
                " gives " + task.obs_layout.Signature() +
                " (same size, other meaning: pass the run's --config; formation change: env.formation_change.body_frame)");
  }
  if (policy.discrete_actions() != discrete) {
    throw Error(std::string("the weights are for ") + (policy.discrete_actions() ? "discrete" : "continuous") +
                " actions, task " + task.name + " takes " + (discrete ? "discrete" : "continuous") + " ones");
  }
  if (static_cast<int>(policy.action_dim()) != action_size) fail("actions of size", policy.action_dim(), action_size);
  if (policy.num_agents() != 0 && static_cast<int>(policy.num_agents()) != task.num_agents) {
    fail("a team of", policy.num_agents(), task.num_agents);
  }
}

namespace {

// `policy` null: uniformly random joint actions.
EvalResult Evaluate(const nn::Policy* policy, proto::Task task, sim::EnvOptions env_options, const EvalOptions& options) {
  env_options.formation_change.contact_ends_episode = false;  // A training signal: measure whole episodes.
  std::unique_ptr<sim::Env> env = sim::MakeEnv(task, env_options);
  if (policy != nullptr) CheckPolicyFitsTask(policy->spec(), env->spec());
  if (options.episodes <= 0) throw Error("eval: --episodes must be positive, got " + std::to_string(options.episodes));
  std::mt19937_64 rng(options.seed * 0x9e3779b97f4a7c15ULL + 3);
  EvalResult result;
  result.defines_risky = env->spec().risky_gap > 0;
  std::vector<double> returns;
  int successes = 0, risky_steps = 0, collisions = 0;
  Eigen::MatrixXf obs;
  for (int e = 0; e < options.episodes; ++e) {
    env->Reset(options.seed + static_cast<uint64_t>(e));
    double team_return = 0;
    bool solved = false;
    for (bool done = false; !done;) {
      env->Observe(&obs);
      const sim::StepResult step = env->Step(policy != nullptr ? policy->Act(obs, rng, options.deterministic).actions
                                                               : env->RandomActions(rng));
      team_return += step.info.team_reward;
      risky_steps += step.info.risky_pairs > 0 ? 1 : 0;
      collisions += step.info.collisions;
      ++result.steps;
      done = step.done;
      solved = done && step.info.success;  // As the rollout collector counts it: at the episode's end.
    }
    returns.push_back(team_return);
    successes += solved ? 1 : 0;
  }
  result.episodes = options.episodes;
  double sum = 0, sq = 0;
  for (double r : returns) sum += r;
  result.mean_return = sum / result.episodes;
  for (double r : returns) sq += (r - result.mean_return) * (r - result.mean_return);
  result.std_return = std::sqrt(sq / result.episodes);
  result.success_rate = static_cast<double>(successes) / result.episodes;
  result.risky_state_rate = static_cast<double>(risky_steps) / result.steps;
  result.collisions_per_episode = static_cast<double>(collisions) / result.episodes;
  return result;
}

}  // namespace

EvalResult EvaluatePolicy(const nn::Policy& policy, proto::Task task, const sim::EnvOptions& env,
                          const EvalOptions& options) {
  return Evaluate(&policy, task, env, options);
}

EvalResult EvaluateRandomPolicy(proto::Task task, const sim::EnvOptions& env, const EvalOptions& options) {
  return Evaluate(nullptr, task, env, options);
}

EvalOptions EvalOptionsFromConfig(const proto::ExperimentConfig& config) {
  EvalOptions options;
  options.episodes = static_cast<int>(config.eval().episodes());
  options.seed = config.eval().seed();
  options.deterministic = true;
  return options;
}

EvalResult EvaluateModeDuringTraining(const nn::Policy& policy, const proto::ExperimentConfig& config) {
  return Evaluate(&policy, config.task(), sim::EnvOptionsFromConfig(config), EvalOptionsFromConfig(config));
}

std::string EvalCsvFields(const EvalResult& r) {
  char text[96];
  std::snprintf(text, sizeof(text), "%.6g,%.6g,", r.mean_return, r.success_rate);
  return text + (r.defines_risky ? std::to_string(r.risky_state_rate) : std::string());
}

}  // namespace pse::rollout
