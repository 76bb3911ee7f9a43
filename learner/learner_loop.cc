#include "learner/learner_loop.h"

#include <spdlog/spdlog.h>

#include "core/error.h"
#include "core/random_text.h"
#include "core/sha256.h"
#include "learner/checkpoint/checkpoint_files.h"
#include "learner/offpolicy/episode_batch.h"
#include "learner/learner_group.h"
#include "learner/mappo/warm_start.h"
#include "rollout/chunks.h"
#include "sim/make_env.h"

namespace pse::learner {
namespace {

// The quantifier's D_g in `elements` order; empty if the estimate does not
// carry every element.
std::vector<double> ElementDegreesOf(const proto::SymmetryEstimate& e, const std::vector<symmetry::GroupElement>& elements) {
  std::vector<double> d(elements.size(), -1);
  for (const proto::GroupElementEstimate& el : e.per_element()) {
    if (!el.has_d_mean()) continue;  // An element without its D: the estimate's overall D serves all.
    for (size_t k = 0; k < elements.size(); ++k) {
      if (static_cast<int>(el.quarter_turns()) == elements[k].quarter_turns() && el.reflected() == elements[k].reflected()) {
        d[k] = el.d_mean();
      }
    }
  }
  for (double v : d)
    if (v < 0) return {};
  return d;
}

}  // namespace

LearnerLoop::LearnerLoop(const proto::ExperimentConfig& config, const std::string& checkpoint_dir, BatchSource* batches,
                         WeightsSink* weights, SymmetryFeed* symmetry, LearnerGroup* group,
                         const WarmStartProgress& warm_start_progress)
    : config_(config),
      checkpoint_dir_(checkpoint_dir),
      batches_(batches),
      weights_(weights),
      symmetry_(symmetry),
      rng_(config.seed() * 104729u + 3),
      group_(group != nullptr && group->distributed() ? group : nullptr) {
  const auto task = sim::MakeTask(config.task(), sim::EnvOptionsFromConfig(config));
  spec_ = task->spec();
  if (config.algorithm() == proto::MAPPO) {
    mappo_ = std::make_unique<MappoLearner>(config, task->spec());
    mappo_->set_group(group_);
  } else {
    if (group_ != nullptr) throw Error("learner: more than one learner trains MAPPO only (services.learners)");
    offpolicy_ = MakeOffPolicyLearner(config, task->spec());
  }
  proto::Checkpoint c;  // Read once: the search for a readable one parses it.
  const std::string newest = leader() ? NewestReadableCheckpoint(checkpoint_dir_, nullptr, &c) : "";
  if (!newest.empty()) {
    // A kept volume (compose, Kubernetes) may hold another run's checkpoints:
    // continuing them under this config would be silently wrong.
    if (c.config().run_id() != config.run_id() || c.config().task() != config.task()) {
      throw Error("learner: " + newest + " belongs to run '" + c.config().run_id() + "' (" +
                  sim::TaskName(c.config().task()) + "), this learner runs '" + config.run_id() + "' (" +
                  sim::TaskName(config.task()) + "): use another --checkpoint-dir (pse up: --out elsewhere), or run '" +
                  c.config().run_id() + "' again (pse up --run " + c.config().run_id() + "), or remove that one to start afresh");
    }
    if (mappo_) {
      mappo_->Load(c);
      // A checkpoint written before the count was kept: its updates' nominal batches.
      env_steps_ = c.has_env_steps() ? c.env_steps()
                                     : mappo_->iteration() * config.mappo().rollout_steps() * config.env().num_envs();
    } else {
      offpolicy_->Load(c);
      stats_.inserted_steps = c.env_steps();
    }
    RestoreRandomState(c.trainer_rng_state(), "learner: checkpoint " + newest, &rng_);
    resumed_ = true;
    spdlog::info("learner: resumed from {} at version {}", newest, version());
  }
  // Whether the run resumed and whether to imitate are rank 0's calls (it
  // alone read the checkpoints); then every rank imitates, alike, before it
  // takes rank 0's state: a rank waiting for that in one collective would give
  // up after learner_group_timeout_s (30 s), and formation change's warm start
  // takes minutes.
  bool imitate = mappo_ && !resumed_ && config.mappo().warm_start().iterations() > 0;
  if (group_ != nullptr) {
    const std::string calls = group_->BroadcastBytes(leader() ? std::string{resumed_ ? 'r' : 'f', imitate ? 'i' : '-'} : "");
    if (calls.size() != 2) throw Error("learner group: rank 0's start-up calls did not arrive whole");
    resumed_ = calls[0] == 'r';
    imitate = calls[1] == 'i';
  }
  if (imitate) {
    spdlog::info("learner: imitating the task's demonstrator for {} iterations before the first weights",
                 config.mappo().warm_start().iterations());
    // With a barrier per iteration: ranks sharing cores drift apart over minutes
    // of imitation, and the first to finish would time out in the collective after it.
    const WarmStartSummary warm = WarmStart(config, *mappo_, rng_, [&](const WarmStartSummary& so_far) {
      if (group_ != nullptr) group_->AllAgree(true);
      if (warm_start_progress) warm_start_progress(so_far);
    });
    env_steps_ += warm.env_steps;  // Steps taken, though not by the learner's policy: they are in the budget (as in pse train).
    spdlog::info("learner: {}", DescribeWarmStart(warm));
  }
  if (group_ != nullptr) ShareRankZeroState();
  if (leader()) Publish();
}

bool LearnerLoop::leader() const { return group_ == nullptr || group_->rank() == 0; }

void LearnerLoop::ShareRankZeroState() {
  // Networks, optimisers, normalisers, k and the update's random stream:
  // after this every rank is rank 0, resumed or fresh.
  proto::Checkpoint mine;
  if (leader()) {
    mappo_->Save(&mine);
    mine.set_trainer_rng_state(RandomStateText(rng_));
    mine.set_env_steps(env_steps_);
  }
  proto::Checkpoint shared;
  if (!shared.ParseFromString(group_->BroadcastBytes(leader() ? mine.SerializeAsString() : std::string()))) {
    throw Error("learner group: rank 0's state did not parse");
  }
  if (!leader()) {
    mappo_->Load(shared);
    RestoreRandomState(shared.trainer_rng_state(), "learner group: rank 0's state", &rng_);
    env_steps_ = shared.env_steps();
  }
  spdlog::info("learner: rank {} of {} holds rank 0's state at version {}", group_->rank(), group_->size(), version());
}

proto::WeightsSnapshot LearnerLoop::Snapshot() const { return mappo_ ? mappo_->Snapshot() : offpolicy_->Snapshot(); }

double LearnerLoop::WeightsChecksum() const {
  const proto::WeightsSnapshot w = Snapshot();
  std::string bytes;
  for (const auto& t : w.tensors()) bytes.append(reinterpret_cast<const char*>(t.data().data()), t.data_size() * sizeof(float));
  const std::string digest = Sha256Hex(bytes);
  return static_cast<double>(std::stoull(digest.substr(0, 12), nullptr, 16));  // 48 bits: exact in a double.
}

symmetry::Lambdas LearnerLoop::SharedLambdas(symmetry::Lambdas l) {
  // Ranks see symmetry estimates at different moments; the augmentation
  // draws must be alike on all of them, so rank 0's λ rules.
  std::vector<double> v = {l.augment, l.loss, l.partial_symmetry ? 1.0 : 0.0, static_cast<double>(l.element_augment.size())};
  v.insert(v.end(), l.element_augment.begin(), l.element_augment.end());
  v.insert(v.end(), l.element_loss.begin(), l.element_loss.end());
  torch::Tensor size = torch::tensor({static_cast<int64_t>(v.size())});
  group_->Broadcast(size, 0);
  v.resize(static_cast<size_t>(size.item<int64_t>()));
  torch::Tensor values = torch::from_blob(v.data(), {static_cast<int64_t>(v.size())}, torch::kFloat64);
  group_->Broadcast(values, 0);
  const size_t k = static_cast<size_t>(v[3]);
  l.augment = v[0];
  l.loss = v[1];
  l.partial_symmetry = v[2] > 0.5;
  l.element_augment.assign(v.begin() + 4, v.begin() + 4 + static_cast<int64_t>(k));
  l.element_loss.assign(v.begin() + 4 + static_cast<int64_t>(k), v.begin() + 4 + 2 * static_cast<int64_t>(k));
  stats_.lambda_augment = l.augment;
  stats_.lambda_loss = l.loss;
  return l;
}

LearnerLoop::~LearnerLoop() = default;

const std::vector<symmetry::GroupElement>& LearnerLoop::elements() const {
  return mappo_ ? mappo_->elements() : offpolicy_->elements();
}

void LearnerLoop::Publish() {
  proto::WeightsSnapshot w = mappo_ ? mappo_->Snapshot() : offpolicy_->Snapshot();
  if (offpolicy_) w.set_exploration_epsilon(offpolicy_->ExplorationAt(stats_.inserted_steps).epsilon);
  weights_unsent_ = !weights_->Publish(w);
  if (weights_unsent_) spdlog::warn("learner: publishing weights version {} timed out; trying again", version());
}

void LearnerLoop::Checkpoint() {
  proto::Checkpoint c;
  *c.mutable_config() = config_;
  if (mappo_) {
    mappo_->Save(&c);
  } else {
    offpolicy_->Save(&c);
  }
  c.set_env_steps(env_steps());
  c.set_trainer_rng_state(RandomStateText(rng_));
  WriteCheckpoint(checkpoint_dir_, version(), c);
  PruneCheckpoints(checkpoint_dir_, config_.services().keep_checkpoints());
  checkpointed_version_ = version();
}

void LearnerLoop::Finish() {
  if (leader() && checkpointed_version_ != version()) Checkpoint();
}

symmetry::Lambdas LearnerLoop::CurrentLambdas() {
  symmetry::Lambdas lambdas;
  // λ = D·e^{−βk} with this learner's own k: the estimate's λ were computed
  // for the version the quantifier last saw, several updates ago.
  const uint64_t k = mappo_ ? mappo_->iteration() : offpolicy_->schedule_iteration();
  const symmetry::ScheduleParams schedule = symmetry::ScheduleFromConfig(config_);
  if (estimate_) {
    lambdas = symmetry::ComputeElementLambdas(schedule, estimate_->d_mean(), ElementDegreesOf(*estimate_, elements()), k);
  } else {
    lambdas = symmetry::ComputeLambdas(schedule, config_.symmetry().fallback_d(), k);
    if (stats_.iterations == 0) {
      spdlog::info("learner: no symmetry estimate yet; using fallback D = {} (λ1 {:.3f}, λ2 {:.3f})",
                   config_.symmetry().fallback_d(), lambdas.augment, lambdas.loss);
    }
  }
  stats_.lambda_augment = lambdas.augment;
  stats_.lambda_loss = lambdas.loss;
  stats_.using_fallback = !estimate_.has_value();
  return lambdas;
}

bool LearnerLoop::RunIteration(std::chrono::milliseconds timeout) {
  RepublishIfUnsent();
  if (auto e = symmetry_->Poll()) {
    if (!estimate_) spdlog::info("learner: first symmetry estimate: D = {:.4f}", e->d_mean());
    estimate_ = std::move(e);
  }
  if (offpolicy_) return RunOffPolicyIteration(timeout);
  // With several ranks each asks for its share of the iteration's steps.
  const uint32_t ranks = group_ != nullptr ? static_cast<uint32_t>(group_->size()) : 1u;
  const uint32_t min_steps = (config_.mappo().rollout_steps() * config_.env().num_envs() + ranks - 1) / ranks;
  if (!held_batch_) {
    const auto asked = std::chrono::steady_clock::now();
    auto chunks = batches_->Next(min_steps, version(), timeout);
    const auto got = std::chrono::steady_clock::now();
    stats_.wait_seconds += std::chrono::duration<double>(got - asked).count();
    if (chunks) {
      try {
        // Checked here, before the ranks agree that each holds a batch: a
        // rank whose batch is refused skips with the others, and theirs keep.
        rollout::RolloutBatch batch = rollout::BatchFromChunks(*chunks);
        mappo_->CheckBatch(batch);
        held_batch_ = std::move(batch);
        held_steps_ = 0;
        for (const auto& c : *chunks) held_steps_ += c.num_steps();
        stats_.prepare_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - got).count();
      } catch (const Error& e) {
        if (stats_.batches_rejected++ == 0) spdlog::warn("learner: dropping a batch: {}", e.what());
      }
    }
  }
  if (group_ != nullptr ? !group_->AllAgree(held_batch_.has_value()) : !held_batch_) return false;
  const rollout::RolloutBatch batch = std::move(*held_batch_);
  held_batch_.reset();
  symmetry::Lambdas lambdas = CurrentLambdas();
  if (group_ != nullptr) lambdas = SharedLambdas(lambdas);
  const auto start = std::chrono::steady_clock::now();
  try {
    stats_.last_update = mappo_->Update(batch, lambdas, rng_);
  } catch (const GroupError&) {
    throw;
  } catch (const Error& e) {  // Refused before any step (shapes are checked on every rank alike).
    if (stats_.batches_rejected++ == 0) spdlog::warn("learner: dropping a batch: {}", e.what());
    return false;
  }
  stats_.last_update_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (stats_.last_update.skipped_steps > 0 && stats_.skipped_steps == 0) {
    spdlog::warn("learner: update {} skipped {} optimiser steps whose gradient was not finite (the weights kept; "
                 "learning rates too large for this task?)", stats_.iterations + 1, stats_.last_update.skipped_steps);
  }
  stats_.skipped_steps += static_cast<uint64_t>(stats_.last_update.skipped_steps);
  ++stats_.iterations;
  stats_.trained_env_steps += held_steps_;
  if (group_ != nullptr) {  // Every rank counts the group's steps, so all reach the budget together.
    torch::Tensor steps = torch::tensor({static_cast<int64_t>(held_steps_)});
    group_->Sum(steps);
    env_steps_ += static_cast<uint64_t>(steps.item<int64_t>());
  } else {
    env_steps_ += held_steps_;
  }
  if (!leader()) return true;
  Publish();
  if (version() % std::max(1u, config_.services().checkpoint_every()) == 0) Checkpoint();
  return true;
}

bool LearnerLoop::RunOffPolicyIteration(std::chrono::milliseconds timeout) {
  const proto::OffPolicyConfig& op = config_.off_policy();
  const auto asked = std::chrono::steady_clock::now();
  auto sampled = batches_->SampleEpisodes(std::max(1u, op.batch_episodes()), version(), timeout);
  stats_.wait_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count();
  if (!sampled) return false;
  stats_.inserted_steps = std::max(stats_.inserted_steps, sampled->inserted_steps);
  const symmetry::Lambdas lambdas = CurrentLambdas();
  const auto start = std::chrono::steady_clock::now();
  try {
    stats_.last_offpolicy = offpolicy_->Update(BatchFromEpisodes(sampled->chunks, spec_), lambdas, rng_);
  } catch (const Error& e) {
    if (stats_.batches_rejected++ == 0) spdlog::warn("learner: dropping a batch: {}", e.what());
    return false;
  }
  stats_.last_update_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ++stats_.iterations;
  // Updates are small and many: weights go out every publish_every updates,
  // checkpoints every checkpoint_every publications.
  const uint32_t publish_every = std::max(1u, op.publish_every());
  if (version() % publish_every == 0) Publish();
  if (version() % (publish_every * std::max(1u, config_.services().checkpoint_every())) == 0) Checkpoint();
  return true;
}

}  // namespace pse::learner
