#include "actor/actor_loop.h"

#include <spdlog/spdlog.h>

#include <numeric>

#include "core/error.h"
#include "rollout/policy_eval.h"

namespace pse::actor {

ActorLoop::ActorLoop(const ActorOptions& options, ChunkSink* sink, WeightsSource* weights)
    : options_(options),
      sink_(sink),
      weights_(weights),
      collector_(options.task, options.env, options.num_envs, options.seed),
      rng_(options.seed * 2654435761u + 11) {
  collector_.set_record_start_states(options.record_sim_states);
}

void ActorLoop::PollWeights() {
  std::optional<proto::WeightsSnapshot> snapshot = weights_->Poll();
  if (!snapshot) return;
  if (policy_ && snapshot->version() <= stats_.policy_version) return;  // Not newer.
  const sim::TaskSpec& spec = collector_.spec();
  try {
    nn::EigenPolicy policy = nn::EigenPolicy::FromSnapshot(*snapshot);
    rollout::CheckPolicyFitsTask(policy.spec(), spec);
    policy_ = std::move(policy);
    stats_.policy_version = snapshot->version();
    rounds_on_version_ = 0;
  } catch (const Error& e) {
    if (stats_.weights_rejected++ == 0) spdlog::warn("actor: ignoring weights version {}: {}", snapshot->version(), e.what());
  }
}

bool ActorLoop::RunRound() {
  PollWeights();
  if (!policy_) return false;
  const auto now = std::chrono::steady_clock::now();
  if (options_.max_rounds_per_version > 0 && rounds_on_version_ >= options_.max_rounds_per_version &&
      std::chrono::duration<double>(now - last_round_).count() < options_.stalled_round_period_s) {
    return false;
  }
  ++rounds_on_version_;
  last_round_ = now;
  rollout::EpisodeStats episodes;
  const rollout::RolloutBatch batch = collector_.Collect(*policy_, options_.chunk_steps, rng_, &episodes);
  rollout::ChunkOrigin origin;
  origin.run_id = options_.run_id;
  origin.actor_id = options_.actor_id;
  origin.first_chunk_seq = next_seq_;
  origin.policy_version = stats_.policy_version;
  origin.task = options_.task;
  origin.level = options_.level;
  origin.env_seed = options_.seed;
  for (const auto& chunk : rollout::ChunksFromBatch(batch, origin)) {
    if (sink_->Send(chunk)) {
      ++stats_.chunks_sent;
    } else {
      ++stats_.chunks_failed;
    }
  }
  next_seq_ += static_cast<uint64_t>(batch.envs);
  stats_.env_steps += static_cast<uint64_t>(batch.steps) * batch.envs;
  stats_.episodes += episodes.returns.size();
  if (!episodes.returns.empty()) {
    stats_.last_mean_return =
        std::accumulate(episodes.returns.begin(), episodes.returns.end(), 0.0) / episodes.returns.size();
  }
  return true;
}

}  // namespace pse::actor
