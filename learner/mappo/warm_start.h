// Warm start (mappo.warm_start): before its first PPO update a fresh MAPPO
// learner imitates the task's hand-written demonstrator
// (sim::Task::DemonstrationActions; formation change: the roundabout). PPO
// alone never finds such a coordinated, non-greedy pattern; started from it,
// PPO improves on it (docs/formation_change.md). pse train and the learner
// service both call this, so both start from the same weights.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>

#include "learner/mappo/mappo.h"
#include "proto/config.pb.h"

namespace pse::learner {

struct WarmStartSummary {
  uint32_t iterations = 0;
  uint32_t learner_driven = 0;     // Of them, the last ones: the learner's mode drove (DAgger).
  uint64_t env_steps = 0;          // Demonstrated steps (pse train counts them in its budget).
  double first_action_loss = 0;    // ImitationStats::action_loss of the first and the last pass.
  double last_action_loss = 0;
  double last_value_loss = 0;
  double demonstrator_return = 0;  // Mean team return of the demonstrator's finished episodes.
  double demonstrator_success = 0; // Their success rate.
  double seconds = 0;
  double collect_seconds = 0;      // Stepping the demonstrations (the demonstrator's beside imitation).
  uint64_t skipped_steps = 0;      // Imitation steps skipped: a gradient that was not finite.
};

// Called after every iteration with the summary so far (for progress output).
using WarmStartProgress = std::function<void(const WarmStartSummary& so_far)>;

// Runs config.mappo().warm_start() on `learner`; does nothing when its
// iterations are 0. The demonstrations step environments of their own,
// seeded from the run's seed (so a run's own rollouts begin as without a
// warm start); the imitation's minibatches are drawn from `rng`.
WarmStartSummary WarmStart(const proto::ExperimentConfig& config, MappoLearner& learner, std::mt19937_64& rng,
                           const WarmStartProgress& progress = nullptr);

// One line for logs: what was imitated and how well.
std::string DescribeWarmStart(const WarmStartSummary& summary);

}  // namespace pse::learner
