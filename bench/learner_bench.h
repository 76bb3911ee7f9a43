// The learner benchmark: MAPPO update throughput, and the cost of PSE — a
// `pse` update (augmentation firing, consistency loss on) against a
// `baseline` update on the same batch, timed in the same run; and for MAPPO
// what the critic's own thread saves.
#pragma once

#include <string>

#include "proto/common.pb.h"

namespace pse::bench {

struct LearnerBenchResult {
  double baseline_samples_per_s = 0;  // Agent-sample rows of the batch per second of update.
  double pse_samples_per_s = 0;       // Same rows (the augmented copies not counted).
  double pse_overhead = 0;            // pse update time / baseline update time.
  // MAPPO: the pse update with the critic on the caller's thread / with its
  // own (mappo.critic_thread, the default); 0 where not measured.
  double critic_thread_speedup = 0;
  int samples = 0;
  std::string Json() const;
};

LearnerBenchResult RunLearnerBench(int rounds, int threads);

// The same for QMIX or MADDPG: one update on 32 sampled navigation episodes
// (25 steps × 3 agents), baseline against pse (the batch joined by its copy,
// consistency on). `samples` counts episode steps.
LearnerBenchResult RunOffPolicyLearnerBench(proto::Algorithm algorithm, int rounds, int threads);

}  // namespace pse::bench
