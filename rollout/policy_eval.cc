#include "rollout/policy_eval.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "sim/make_env.h"

namespace pse::rollout {

namespace {

// `policy` null: uniformly random joint actions.
EvalResult Evaluate(const nn::Policy* policy, proto::Task task, sim::EnvOptions env_options, const EvalOptions& options) {
  env_options.formation_change.contact_ends_episode = false;  // A training signal: measure whole episodes.
  std::unique_ptr<sim::Env> env = sim::MakeEnv(task, env_options);
  if (policy != nullptr) CheckPolicyFitsTask(policy->spec(), env->spec());
  if (options.episodes <= 0) throw Error("eval: --episodes must be positive, got " + std::to_string(options.episodes));
  std::mt19937_64 rng(options.seed * 0x9e3779b97f4a7c15ULL + 3);
  EvalTally tally(env->spec());
  Eigen::MatrixXf obs;
  for (int e = 0; e < options.episodes; ++e) {
    env->Reset(options.seed + static_cast<uint64_t>(e));
    for (bool done = false; !done;) {
      env->Observe(&obs);
      const sim::StepResult step = env->Step(policy != nullptr ? policy->Act(obs, rng, options.deterministic).actions
                                                               : env->RandomActions(rng));
      tally.AddStep(step);
      done = step.done;
    }
  }
  return tally.Result();
}

}  // namespace

void EvalTally::AddStep(const sim::StepResult& step) {
  episode_return_ += step.info.team_reward;
  risky_steps_ += step.info.risky_pairs > 0 ? 1 : 0;
  collisions_ += step.info.collisions;
  ++result_.steps;
  if (!step.done) return;
  returns_.push_back(episode_return_);
  episode_return_ = 0;
  successes_ += step.info.success ? 1 : 0;  // As the rollout collector counts it: at the episode's end.
}

EvalResult EvalTally::Result() const {
  EvalResult result = result_;
  result.episodes = static_cast<int>(returns_.size());
  if (result.episodes == 0) return result;
  double sum = 0, sq = 0;
  for (double r : returns_) sum += r;
  result.mean_return = sum / result.episodes;
  result.mean_return_per_agent = result.mean_return / std::max(1, agents_);
  for (double r : returns_) sq += (r - result.mean_return) * (r - result.mean_return);
  result.std_return = std::sqrt(sq / result.episodes);
  result.success_rate = static_cast<double>(successes_) / result.episodes;
  result.risky_state_rate = result.steps > 0 ? static_cast<double>(risky_steps_) / result.steps : 0;
  result.collisions_per_episode = static_cast<double>(collisions_) / result.episodes;
  return result;
}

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
