// The learner service's work, without any transport: take a batch of chunks,
// apply the MAPPO+PSE update (QMIX, MADDPG: sampled whole episodes) with the
// newest λ, publish the new versioned weights, checkpoint every K iterations,
// and resume from the newest checkpoint (networks, targets, optimisers; the
// replay keeps its own table) when started again. The DDS service (learner_service.cc)
// plugs bus endpoints into the three interfaces of learner_endpoints.h; tests
// plug fakes. Not thread-safe.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "learner/learner_endpoints.h"
#include "learner/mappo/mappo.h"
#include "learner/offpolicy/offpolicy_learner.h"
#include "learner/mappo/warm_start.h"
#include "rollout/rollout.h"
#include "proto/config.pb.h"
#include "proto/symmetry.pb.h"
#include "proto/trajectory.pb.h"
#include "proto/weights.pb.h"

namespace pse::learner {

struct LearnerLoopStats {
  uint64_t iterations = 0;        // Done by this process.
  uint64_t trained_env_steps = 0; // MAPPO: env steps of the batches this rank trained on.
  double wait_seconds = 0;        // Waiting for batches (a saturated learner waits ~0).
  double prepare_seconds = 0;     // Turning chunks into a batch.
  uint64_t batches_rejected = 0;  // Batches dropped: chunks that did not form one, shapes, NaN.
  uint64_t skipped_steps = 0;     // MAPPO optimiser steps skipped: a gradient that was not finite.
  double lambda_augment = 0, lambda_loss = 0;  // In use.
  bool using_fallback = true;     // No symmetry estimate yet.
  double last_update_seconds = 0;
  UpdateStats last_update;             // MAPPO.
  OffPolicyStats last_offpolicy;       // QMIX, MADDPG.
  uint64_t inserted_steps = 0;         // Off-policy: the replay's count.
};

class LearnerGroup;

class LearnerLoop {
 public:
  // Resumes from the newest checkpoint in `checkpoint_dir` if there is one,
  // and publishes the current weights at once (actors start from them).
  //
  // With a `group` of several ranks (MAPPO only; not owned): rank 0 resumes
  // and hands its whole state to the others, each rank asks for its share of
  // an iteration's env steps, an iteration runs only when every rank holds a
  // batch it can train on (a rank without one keeps what it has for the next
  // try; a refused batch, NaN say, is dropped and counted on its rank), every rank
  // uses rank 0's λ, and only rank 0 publishes and checkpoints. A failed
  // collective throws pse::Error: the ranks restart together.
  //
  // A fresh MAPPO learner first runs mappo.warm_start (every rank), reporting to
  // `warm_start_progress` after every iteration.
  LearnerLoop(const proto::ExperimentConfig& config, const std::string& checkpoint_dir, BatchSource* batches,
              WeightsSink* weights, SymmetryFeed* symmetry, LearnerGroup* group = nullptr,
              const WarmStartProgress& warm_start_progress = nullptr);
  ~LearnerLoop();

  // One iteration; false if no batch came within `timeout`. Weights whose
  // publication failed are sent again first: actors would otherwise wait
  // for them (or act on a dead learner's) until an update, which needs their data.
  bool RunIteration(std::chrono::milliseconds timeout);
  // Sends the current weights again if their publication failed (RunIteration
  // does it first; a learner done with its budget calls this instead).
  void RepublishIfUnsent() {
    if (weights_unsent_ && leader()) Publish();
  }

  uint64_t version() const { return mappo_ ? mappo_->iteration() : offpolicy_->updates(); }
  // Env steps trained on since the run began: MAPPO, the group's batches and
  // the warm start's demonstrations, carried through checkpoints; off-policy,
  // the replay table's inserted steps. What total_env_steps budgets.
  uint64_t env_steps() const { return offpolicy_ ? stats_.inserted_steps : env_steps_; }
  // The end of training: writes the final checkpoint (rank 0; unless this
  // version has one already). The weights stay published.
  void Finish();
  bool off_policy() const { return offpolicy_ != nullptr; }
  bool resumed() const { return resumed_; }
  // A digest of the current weights (the first 48 bits of their SHA-256), to
  // check that data-parallel ranks agree.
  double WeightsChecksum() const;
  proto::WeightsSnapshot Snapshot() const;  // The current weights, as published.
  const LearnerLoopStats& stats() const { return stats_; }

 private:
  void Publish();
  void Checkpoint();
  bool RunOffPolicyIteration(std::chrono::milliseconds timeout);
  symmetry::Lambdas CurrentLambdas();
  symmetry::Lambdas SharedLambdas(symmetry::Lambdas lambdas);
  void ShareRankZeroState();
  bool leader() const;
  const std::vector<symmetry::GroupElement>& elements() const;

  proto::ExperimentConfig config_;
  std::string checkpoint_dir_;
  BatchSource* batches_;
  WeightsSink* weights_;
  SymmetryFeed* symmetry_;
  sim::TaskSpec spec_;
  std::unique_ptr<MappoLearner> mappo_;          // One of the two.
  std::unique_ptr<OffPolicyLearner> offpolicy_;
  std::mt19937_64 rng_;
  std::optional<proto::SymmetryEstimate> estimate_;
  LearnerGroup* group_ = nullptr;
  std::optional<rollout::RolloutBatch> held_batch_;  // A rank's batch waiting for the others'.
  uint64_t held_steps_ = 0;                           // Its env steps.
  uint64_t env_steps_ = 0;                            // MAPPO: env_steps().
  std::optional<uint64_t> checkpointed_version_;
  bool resumed_ = false;
  bool weights_unsent_ = false;  // The newest Publish failed.
  LearnerLoopStats stats_;
};

}  // namespace pse::learner
