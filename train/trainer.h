// Synchronous single-process training: a vector of environments stepped with
// the Eigen policy, then one MAPPO(+PSE) update, repeated until the step
// budget; no DDS. Prints progress, writes a CSV per iteration and checkpoints
// every K iterations; `resume` continues from the newest checkpoint with the
// same results as an uninterrupted run (same seed, same thread count).
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "train/symmetry_source.h"
#include "proto/config.pb.h"

namespace pse::train {

struct TrainOptions {
  proto::ExperimentConfig config;   // Validated; task, level, variant, seed, budget, hyper-parameters.
  std::string out_dir = "runs/train";
  bool resume = false;
  double progress_period_s = 2.0;   // Seconds between progress lines (0: every iteration).
  int threads = 1;                  // LibTorch threads for updates.
  bool quiet = false;               // No progress lines (the run's header and summary stay).
};

struct TrainSummary {
  uint64_t env_steps = 0;
  uint64_t iterations = 0;
  uint64_t episodes = 0;
  // Over the last 100 finished episodes (team return, task's scale); none
  // when no episode ended (a budget the warm start used up, a short bench).
  std::optional<double> mean_return;
  double seconds = 0;
  // Where the time went (this run's part, without checkpoint writes).
  double env_seconds = 0;        // Stepping, observing, resetting.
  double inference_seconds = 0;  // The Eigen policy acting.
  double update_seconds = 0;     // MAPPO updates.
  uint64_t update_samples = 0;   // Agent-sample rows trained on (augmented copies included), per epoch pass.
  std::string csv_path;
};

// Throws pse::Error for an unusable output folder or a checkpoint that does not fit.
TrainSummary Train(const TrainOptions& options, SymmetrySource& symmetry);

// Mean team return of a uniformly random policy over `episodes` episodes.
double RandomPolicyReturn(const proto::ExperimentConfig& config, int episodes);

// The CSV columns, in order (the first ones are deterministic for a seed).
extern const char* const kTrainCsvHeader;

}  // namespace pse::train
