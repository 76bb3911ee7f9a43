#include "learner/learner_loop.h"

#include <spdlog/spdlog.h>

#include "core/error.h"
#include "core/random_text.h"
#include "learner/checkpoint_files.h"
#include "rollout/chunks.h"
#include "sim/make_env.h"

namespace pse::learner {
namespace {

// The quantifier's per-element λ in `elements` order; `overall` unchanged if
// the estimate does not carry every element.
symmetry::Lambdas ElementLambdasOf(const proto::SymmetryEstimate& e, const std::vector<symmetry::GroupElement>& elements,
                                   symmetry::Lambdas overall) {
  std::vector<double> augment(elements.size(), -1), loss(elements.size(), -1);
  for (const proto::GroupElementEstimate& el : e.per_element()) {
    if (!el.has_lambda_augment()) continue;
    for (size_t k = 0; k < elements.size(); ++k) {
      if (static_cast<int>(el.quarter_turns()) == elements[k].quarter_turns() && el.reflected() == elements[k].reflected()) {
        augment[k] = el.lambda_augment();
        loss[k] = el.lambda_loss();
      }
    }
  }
  for (double a : augment)
    if (a < 0) return overall;
  overall.element_augment = augment;
  overall.element_loss = loss;
  return overall;
}

}  // namespace

LearnerLoop::LearnerLoop(const proto::ExperimentConfig& config, const std::string& checkpoint_dir, BatchSource* batches,
                         WeightsSink* weights, SymmetryFeed* symmetry)
    : config_(config),
      checkpoint_dir_(checkpoint_dir),
      batches_(batches),
      weights_(weights),
      symmetry_(symmetry),
      rng_(config.seed() * 104729u + 3) {
  const auto task = sim::MakeTask(config.task(), sim::EnvOptionsFromConfig(config));
  learner_ = std::make_unique<MappoLearner>(config, task->spec());
  const std::string newest = NewestCheckpoint(checkpoint_dir_);
  if (!newest.empty()) {
    const proto::Checkpoint c = ReadCheckpoint(newest);
    // A kept volume (compose, Kubernetes) may hold another run's checkpoints:
    // continuing them under this config would be silently wrong.
    if (c.config().run_id() != config.run_id() || c.config().task() != config.task()) {
      throw Error("learner: " + newest + " belongs to run '" + c.config().run_id() + "' (" +
                  sim::TaskName(c.config().task()) + "), this learner runs '" + config.run_id() + "' (" +
                  sim::TaskName(config.task()) + "): use another --checkpoint-dir, or remove that one to start afresh");
    }
    learner_->Load(c);
    RestoreRandomState(c.trainer_rng_state(), "learner: checkpoint " + newest, &rng_);
    resumed_ = true;
    spdlog::info("learner: resumed from {} at version {}", newest, learner_->iteration());
  }
  Publish();
}

LearnerLoop::~LearnerLoop() = default;

void LearnerLoop::Publish() {
  if (!weights_->Publish(learner_->Snapshot())) spdlog::warn("learner: publishing weights version {} timed out", version());
}

void LearnerLoop::Checkpoint() {
  proto::Checkpoint c;
  *c.mutable_config() = config_;
  learner_->Save(&c);
  c.set_trainer_rng_state(RandomStateText(rng_));
  WriteCheckpoint(checkpoint_dir_, learner_->iteration(), c);
}

bool LearnerLoop::RunIteration(std::chrono::milliseconds timeout) {
  if (auto e = symmetry_->Poll()) {
    if (!estimate_) spdlog::info("learner: first symmetry estimate: D = {:.4f}", e->d_mean());
    estimate_ = std::move(e);
  }
  const uint32_t min_steps = config_.mappo().rollout_steps() * config_.env().num_envs();
  auto chunks = batches_->Next(min_steps, version(), timeout);
  if (!chunks) return false;
  rollout::RolloutBatch batch;
  try {
    batch = rollout::BatchFromChunks(*chunks);
  } catch (const Error& e) {
    if (stats_.batches_rejected++ == 0) spdlog::warn("learner: dropping a batch: {}", e.what());
    return false;
  }
  symmetry::Lambdas lambdas;
  if (estimate_) {
    lambdas.augment = estimate_->lambda_augment();
    lambdas.loss = estimate_->lambda_loss();
    lambdas.partial_symmetry = estimate_->regime() != proto::C2_NONE;
    if (config_.symmetry().per_element_lambda()) {
      lambdas = ElementLambdasOf(*estimate_, learner_->elements(), lambdas);
    }
  } else {
    lambdas = symmetry::ComputeLambdas(symmetry::ScheduleFromConfig(config_), config_.symmetry().fallback_d(), version());
    if (stats_.iterations == 0) {
      spdlog::info("learner: no symmetry estimate yet; using fallback D = {} (λ1 {:.3f}, λ2 {:.3f})",
                   config_.symmetry().fallback_d(), lambdas.augment, lambdas.loss);
    }
  }
  const auto start = std::chrono::steady_clock::now();
  try {
    stats_.last_update = learner_->Update(batch, lambdas, rng_);
  } catch (const Error& e) {
    if (stats_.batches_rejected++ == 0) spdlog::warn("learner: dropping a batch: {}", e.what());
    return false;
  }
  stats_.last_update_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats_.lambda_augment = lambdas.augment;
  stats_.lambda_loss = lambdas.loss;
  stats_.using_fallback = !estimate_.has_value();
  ++stats_.iterations;
  Publish();
  if (version() % std::max(1u, config_.services().checkpoint_every()) == 0) Checkpoint();
  return true;
}

}  // namespace pse::learner
