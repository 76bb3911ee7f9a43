// The learner benchmark: the update cost of PSE as the configs run it. For
// MAPPO a `baseline` update, the config's own PSE update and pse-d4's (every
// element of D4 joining each update) on one batch of the config's shape,
// λ = 1 (what D = 1 gives early in a run), timed interleaved in the same run,
// per update and per env step of the batch; the config's PSE update again with
// one element alone in C1 (the group's first; navigation's levels 4 and 8 keep
// the flip alone, where symmetry.join_at_most joins its copy: the same cost;
// a config that draws uniformly draws the lone element in 1/|G| of its
// updates, as it would train, and this one draw may read 0 copies); and what
// the critic's own thread saves; and an optimiser step of the config's actor
// and critic tensors, LibTorch's Adam against learner/flat_adam.h's. For QMIX
// and MADDPG a baseline update against a pse one.
#pragma once

#include <string>

#include "proto/common.pb.h"
#include "proto/config.pb.h"

namespace pse::bench {

struct LearnerBenchResult {
  double baseline_samples_per_s = 0;  // Agent-sample rows of the batch per second of update.
  double pse_samples_per_s = 0;       // Same rows (the augmented copies not counted).
  double pse_overhead = 0;            // pse update time / baseline update time.
  // MAPPO only (0 where not measured):
  double pse_d4_overhead = 0;        // pse-d4 update time / baseline update time.
  double baseline_ms = 0, pse_ms = 0, pse_d4_ms = 0;  // Per update (the best round).
  double pse_copies = 0, pse_d4_copies = 0;           // Transformed copies trained per update.
  // The config's PSE with one element alone at λ = 1 (the others 0).
  double pse_one_element_overhead = 0, pse_one_element_ms = 0, pse_one_element_copies = 0;
  bool pse_in_place = false;  // The config's pse replaces samples in place (symmetry.augment IN_PLACE): 0 copies.
  int env_steps = 0;                                  // Of the batch: the per-env-step costs divide by it.
  // The pse update with the critic on the caller's thread / with its own
  // (mappo.critic_thread, the default).
  double critic_thread_speedup = 0;
  // One Adam step of the actor's and the critic's tensors (random gradients):
  // torch::optim::Adam's time over FlatAdam's, interleaved, the best round's.
  double flat_adam_speedup = 0, adam_step_us = 0, flat_adam_step_us = 0;
  int samples = 0;
  std::string Json() const;
};

// The configs a MAPPO bench times; the batch has the baseline's shape
// (env.num_envs × mappo.rollout_steps of its task).
struct MappoBenchConfigs {
  proto::ExperimentConfig baseline, pse, pse_d4;
};
LearnerBenchResult RunLearnerBench(const MappoBenchConfigs& configs, int rounds, int threads);

// The same for QMIX or MADDPG: one update on 32 sampled navigation episodes
// (25 steps × 3 agents), baseline against pse (the batch joined by its copy,
// consistency on). `samples` counts episode steps.
LearnerBenchResult RunOffPolicyLearnerBench(proto::Algorithm algorithm, int rounds, int threads);

}  // namespace pse::bench
