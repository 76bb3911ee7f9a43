// The replay-table benchmark: inserting whole episodes into the off-policy
// table (bounded, rate-limited, thread-safe) and sampling 32-episode batches
// from it, against a plain in-process copy of the same episodes into and out
// of a std::deque, timed in the same run. Ratios are table rate / plain rate.
#pragma once

#include <string>

namespace pse::bench {

struct ReplayBenchResult {
  int episodes = 0;                 // Distinct episodes inserted per round.
  double episode_bytes = 0;         // Mean serialised size.
  double insert_per_s = 0, plain_insert_per_s = 0;  // Episodes per second.
  double sample_per_s = 0, plain_sample_per_s = 0;  // Sampled episodes per second.
  double insert_ratio() const { return insert_per_s / plain_insert_per_s; }
  double sample_ratio() const { return sample_per_s / plain_sample_per_s; }
  std::string Json() const;
};

ReplayBenchResult RunReplayBench(int episodes, int rounds);

}  // namespace pse::bench
