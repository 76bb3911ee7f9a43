// Running a trained policy for whole episodes and measuring it the way the
// paper reports real-robot runs: mean team return, success rate and the rate
// of risky states (two robots closer than the task's risky gap, 5 cm for the
// e-puck formation change). What `pse eval` prints.
//
//   EvalResult r = EvaluatePolicy(policy, proto::FORMATION_CHANGE, env_options, {.episodes = 20});
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "nn/eigen_policy.h"
#include "proto/config.pb.h"
#include "rollout/policy_fit.h"
#include "sim/env.h"

namespace pse::rollout {

struct EvalOptions {
  int episodes = 10;
  uint64_t seed = 1000000;    // Episode e resets with seed + e: runs are reproducible.
  bool deterministic = true;  // The policy's mode (argmax / mean), as deployed on a robot.
};

// The evaluation a run's config asks of training (config.eval): its episodes
// and seed, the mode.
EvalOptions EvalOptionsFromConfig(const proto::ExperimentConfig& config);

struct EvalResult {
  int episodes = 0;
  int steps = 0;
  double mean_return = 0, std_return = 0;  // Team return, the task's reported scale (docs/tasks.md, "Returns").
  double mean_return_per_agent = 0;        // mean_return / agents: EPyMARL's common-reward scale.
  double success_rate = 0;                 // Episodes that ended solved.
  bool defines_risky = false;              // False: the task has no risky gap (rate stays 0).
  double risky_state_rate = 0;             // Steps with at least one risky pair / all steps.
  double collisions_per_episode = 0;
};

// Sums steps and episodes into an EvalResult: what EvaluatePolicy and the
// motion-capture loop (robot/mocap_bridge.h) both count.
class EvalTally {
 public:
  explicit EvalTally(const sim::TaskSpec& spec) : agents_(spec.num_agents) { result_.defines_risky = spec.risky_gap > 0; }
  // One step; an episode ends on the step whose result says done.
  void AddStep(const sim::StepResult& step);
  // The result of the episodes ended so far (zeros before the first).
  EvalResult Result() const;

 private:
  EvalResult result_;
  int agents_;
  std::vector<double> returns_;
  double episode_return_ = 0;
  int successes_ = 0, risky_steps_ = 0, collisions_ = 0;
};

// Throws pse::Error if the policy does not fit the task.
EvalResult EvaluatePolicy(const nn::Policy& policy, proto::Task task, const sim::EnvOptions& env,
                          const EvalOptions& options);

// The same measures for uniformly random joint actions: the floor a trained
// policy is compared with.
EvalResult EvaluateRandomPolicy(proto::Task task, const sim::EnvOptions& env, const EvalOptions& options);

// The deployed policy's measures while it trains (config.eval): its mode on
// the run's task and world, config.eval().episodes episodes from eval.seed.
EvalResult EvaluateModeDuringTraining(const nn::Policy& policy, const proto::ExperimentConfig& config);

// "eval_return,eval_success,eval_risky" values for a CSV row (risky empty
// where the task defines no risky gap).
std::string EvalCsvFields(const EvalResult& result);

}  // namespace pse::rollout
