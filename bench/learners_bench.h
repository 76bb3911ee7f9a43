// The data-parallel learner benchmark: one MAPPO iteration on a navigation
// batch (32 envs × 50 steps × 3 agents, PSE augmentation and consistency on)
// by one learner, against two ranks over c10d Gloo on loopback that each take
// half the envs, timed in the same run. Two ranks are two threads of this
// process, one LibTorch thread each: on a 2-core machine they share the cores
// with nothing else, which is the most this machine can show.
#pragma once

#include <cstdint>
#include <string>

namespace pse::bench {

struct LearnersBenchResult {
  int samples = 0;                   // Agent-sample rows of the whole batch.
  double one_updates_per_s = 0;      // Iterations per second, one learner.
  double two_updates_per_s = 0;      // Iterations per second, two ranks.
  double speedup = 0;                // two / one.
  double collective_share = 0;       // Rank 0's time in all-reduces / its iteration time.
  uint64_t allreduce_bytes = 0;      // Reduced per iteration, per rank.
  int allreduces = 0;                // Collectives per iteration, per rank.
  std::string Json() const;
};

LearnersBenchResult RunLearnersBench(int rounds);

}  // namespace pse::bench
