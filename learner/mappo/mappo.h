// MAPPO with PSE (DESIGN.md §1): GAE(λ), PPO clipping, value clipping, Huber
// value loss, value and advantage normalisation, entropy bonus, epochs ×
// minibatches, grad-norm clipping, Adam; plus symmetry augmentation with
// probability λ1 and the consistency loss λ2·(S_π + S_V).
//
// The consistency loss reuses the forward passes of the transformed copies:
// one actor pass over [o; g·o] and one critic pass over [s; g·s] give the PPO
// terms of both halves and S_π, S_V together. LibTorch stays behind this
// header (pimpl). Construction throws pse::Error for a config it cannot run.
// With mappo.critic_thread the critic's half of each minibatch runs on a
// thread the learner owns, beside the actor's half on the caller's: the two
// networks share nothing but the minibatch's rows. Not thread-safe.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "rollout/rollout.h"
#include "proto/checkpoint.pb.h"
#include "proto/config.pb.h"
#include "symmetry/group.h"
#include "symmetry/schedule.h"

namespace pse::learner {

class LearnerGroup;

struct UpdateStats {
  double policy_loss = 0, value_loss = 0, entropy = 0;
  double consistency_policy = 0;  // S_π (0 when λ2 = 0).
  double consistency_value = 0;   // S_V.
  double approx_kl = 0, clip_fraction = 0;
  bool augmented = false;         // Augmentation fired this iteration.
  int augment_element = 0;        // 1-based index into the learner's group elements (NonIdentityElements order); 0: none.
  int samples = 0;                // Agent-sample rows trained on (augmented copies included).
  int skipped_steps = 0;          // Optimiser steps skipped: their gradient was not finite (the weights kept).
};

// One imitation pass (MappoLearner::Imitate), means over its minibatches.
struct ImitationStats {
  double action_loss = 0;  // Gaussian: squared error of the means to the demonstrated actions; discrete: −log π(a | o).
  double value_loss = 0;   // The critic against the demonstrations' returns (PPO's value loss).
  int skipped_steps = 0;   // As UpdateStats'.
};

class MappoLearner {
 public:
  MappoLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec);
  ~MappoLearner();

  // One iteration on fresh on-policy data; advances the iteration counter k.
  // A batch CheckBatch refuses throws pse::Error before any step; with a
  // group, on every rank alike (one rank's NaN skips the update on all).
  UpdateStats Update(const rollout::RolloutBatch& batch, const symmetry::Lambdas& lambdas, std::mt19937_64& rng);

  // Fits the actor to the batch's actions (its σ untouched) and the critic
  // to their returns, `epochs` passes of mappo.num_minibatches minibatches
  // (mappo.warm_start: the batch is a demonstrator's). Updates the
  // normalisers as Update does; leaves k alone (λ's schedule starts with
  // PPO). Uses this learner's data only, whatever its group.
  // `lr` > 0: both optimisers' learning rate for this call (then PPO's again).
  ImitationStats Imitate(const rollout::RolloutBatch& batch, uint32_t epochs, std::mt19937_64& rng, double lr = 0);

  // Throws pse::Error naming why `batch` cannot be trained on: another
  // task's shapes, or NaN or infinite values. Touches no other rank.
  void CheckBatch(const rollout::RolloutBatch& batch) const;

  // Weights for actors (version = iteration).
  proto::WeightsSnapshot Snapshot() const;
  uint64_t iteration() const;

  // Networks, optimisers, normaliser and k into / out of a checkpoint.
  void Save(proto::Checkpoint* checkpoint) const;
  void Load(const proto::Checkpoint& checkpoint);

  // The non-identity group elements augmentation draws from, in the order
  // per-element λ are given (symmetry::NonIdentityElements).
  const std::vector<symmetry::GroupElement>& elements() const;

  // Data-parallel training: this learner is one rank of `group` (not owned;
  // it must outlive the learner), and Update gets the rank's share of the
  // iteration's envs (RankShare over envs; every rank the same steps and
  // envs). The reward and value normalisers, the advantage normalisation and
  // the minibatches then span every rank's data, and gradients are summed
  // across ranks before each step, so all ranks hold the same parameters and
  // match one learner given the whole batch. Every rank must pass the same
  // rng state and λ. nullptr or a group of one: one learner.
  void set_group(LearnerGroup* group);

  // Test hooks: force the augmentation decision and its group element
  // (1-based, NonIdentityElements order: for C4 the number of quarter turns).
  // symmetry.augment JOIN (or an IN_PLACE update join_at_most switches to
  // JOIN) only: IN_PLACE draws per state from λ1 (give one element λ1 = 1 to
  // force it).
  void set_forced_augmentation(int element) { forced_element_ = element; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int forced_element_ = 0;  // 0: draw as the method says.
};

// Threads LibTorch and the BLAS under it may use for updates (results are
// reproducible for a fixed count).
void SetLearnerThreads(int threads);

// The model spec of a task and config (hidden sizes default to 64, 64).
proto::ModelSpec MakeModelSpec(const proto::ExperimentConfig& config, const sim::TaskSpec& spec);

}  // namespace pse::learner
