#include "actor/actor_loop.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "rollout/policy_eval.h"
#include "sim/task_specs.h"

namespace pse::actor {

ActorOptions ActorOptionsFromConfig(const proto::ExperimentConfig& config) {
  ActorOptions o;
  o.run_id = config.run_id();
  o.task = config.task();
  o.env = sim::EnvOptionsFromConfig(config);
  o.num_envs = static_cast<int>(config.env().num_envs());
  o.two_lanes = config.services().actor_lanes() >= 2;
  o.chunk_steps = static_cast<int>(config.mappo().rollout_steps());
  o.whole_episodes = config.algorithm() != proto::MAPPO;
  o.seed = config.seed();
  o.sim_state_horizon = static_cast<int>(config.symmetry().horizon());
  o.max_policy_lag = config.services().max_policy_lag();
  o.max_rounds_per_version = static_cast<int>(config.services().actor_rounds_per_version());
  o.weights_gate = rollout::WeightsGateOptionsFromConfig(config);
  return o;
}

ActorLoop::ActorLoop(const ActorOptions& options, ChunkSink* sink, WeightsSource* weights, CreditLink* credit)
    : options_(options),
      sink_(sink),
      weights_(weights),
      credit_(options.whole_episodes ? nullptr : credit),  // Off-policy: the table's rate limiter paces.
      gate_(options.weights_gate),
      rng_(options.seed * 2654435761u + 11) {
  if (options.whole_episodes) {
    episodes_ = std::make_unique<rollout::EpisodeCollector>(options.task, options.env, options.num_envs, options.seed);
    episodes_->set_record_sim_states(options.record_sim_states);
  } else {
    collector_ = std::make_unique<rollout::RolloutCollector>(options.task, options.env, options.num_envs, options.seed);
    collector_->set_record_sim_states(options.record_sim_states, options.sim_state_horizon);
    collector_->set_two_lanes(options.two_lanes);
  }
}

void ActorLoop::PollWeights() {
  std::optional<proto::WeightsSnapshot> snapshot = weights_->Poll();
  if (!snapshot) return;
  std::string reason, detail;
  const rollout::WeightsGate::Verdict verdict = gate_.Check(*snapshot, &reason, &detail);
  if (verdict != rollout::WeightsGate::Verdict::kRefuse && snapshot->learner_epoch() == gate_.epoch()) {
    stats_.newest_version_seen = std::max(stats_.newest_version_seen, snapshot->version());
  }
  switch (verdict) {
    case rollout::WeightsGate::Verdict::kNotNewer:
      return;
    case rollout::WeightsGate::Verdict::kRefuse:
      ++stats_.weights_refused;
      if (options_.on_weights_refused) options_.on_weights_refused(reason, detail);
      return;
    case rollout::WeightsGate::Verdict::kAdopt:
      break;
  }
  const sim::TaskSpec& spec = episodes_ ? episodes_->spec() : collector_->spec();
  try {
    nn::EigenPolicy policy = nn::EigenPolicy::FromSnapshot(*snapshot);
    rollout::CheckPolicyFitsTask(policy.spec(), spec);
    policy_ = std::move(policy);
    exploration_ = snapshot->algorithm() == proto::QMIX
                       ? rollout::Exploration::EpsilonGreedy(snapshot->exploration_epsilon())
                       : rollout::Exploration{};  // Sample the policy (MAPPO's, MADDPG's Gumbel-softmax actor).
    stats_.policy_version = snapshot->version();
    if (snapshot->learner_epoch() != gate_.epoch()) stats_.newest_version_seen = snapshot->version();
    gate_.Adopt(*snapshot);
    rounds_on_version_ = 0;
  } catch (const Error& e) {
    ++stats_.weights_rejected;
    if (e.what() != last_rejection_) {  // Each new cause once: a learner re-sends its weights every version.
      spdlog::warn("actor: ignoring weights version {}: {}", snapshot->version(), e.what());
      last_rejection_ = e.what();
    }
  }
}

void ActorLoop::ReportProgress(std::chrono::steady_clock::time_point now) {
  credit_->Report(stats_.rounds, static_cast<uint32_t>(options_.num_envs * options_.chunk_steps));
  next_report_ = now + std::chrono::milliseconds(250);
}

void ActorLoop::CountWait(std::chrono::steady_clock::time_point now) {
  const double waited = std::chrono::duration<double>(now - waiting_since_).count();
  if (waiting_ == Wait::kCredit) stats_.wait_credit_seconds += waited;
  if (waiting_ == Wait::kWeights) stats_.wait_weights_seconds += waited;
  waiting_ = Wait::kNone;
}

bool ActorLoop::MayStep(std::chrono::steady_clock::time_point now, Wait* cause) {
  *cause = Wait::kWeights;
  if (!policy_) return false;
  if (credit_ != nullptr) {
    const std::optional<uint64_t> allowed = credit_->RoundsAllowed();
    const std::optional<uint64_t> learner = credit_->LearnerVersion();
    // Its newer weights refused or lost (a clock behind, a learner resumed
    // elsewhere): what it would step now is dropped as stale on arrival.
    const bool too_old = learner && stats_.policy_version + options_.max_policy_lag < *learner;
    if (!too_old && allowed && stats_.rounds < *allowed) return true;
    // Too old, it goes quiet: its granted rounds would count as coming, and the
    // replay gives them to others once it has not heard it for actor_credit_timeout_s.
    if (!too_old && now >= next_report_) ReportProgress(now);  // Heard again soon: a replay that restarted learns of this actor.
    *cause = too_old ? Wait::kWeights : Wait::kCredit;
    return false;
  }
  return options_.max_rounds_per_version <= 0 || rounds_on_version_ < options_.max_rounds_per_version ||
         std::chrono::duration<double>(now - last_round_).count() >= options_.stalled_round_period_s;
}

bool ActorLoop::RunRound() {
  PollWeights();
  const auto now = options_.now();
  CountWait(now);
  Wait cause = Wait::kNone;
  if (!MayStep(now, &cause)) {
    waiting_ = cause;
    waiting_since_ = now;
    return false;
  }
  ++rounds_on_version_;
  last_round_ = now;
  rollout::EpisodeStats episodes;
  stats_.env_steps += static_cast<uint64_t>(CollectRound(&episodes));
  ++stats_.rounds;
  if (credit_ != nullptr) ReportProgress(options_.now());
  stats_.episodes += episodes.returns.size();
  if (!episodes.returns.empty()) {
    const double sum = std::accumulate(episodes.returns.begin(), episodes.returns.end(), 0.0);
    stats_.last_mean_return = sum / episodes.returns.size();
    stats_.return_sum += sum;
  }
  return true;
}

int ActorLoop::CollectRound(rollout::EpisodeStats* stats) {
  std::vector<proto::TrajectoryChunk> chunks;
  if (episodes_) {
    chunks = episodes_->Collect(&*policy_, exploration_, rng_, stats);
    for (size_t e = 0; e < chunks.size(); ++e) {
      proto::TrajectoryChunk& c = chunks[e];
      c.set_run_id(options_.run_id);
      c.set_actor_id(options_.actor_id);
      c.set_actor_incarnation(options_.incarnation);
      c.set_chunk_seq(next_seq_ + e);
      c.set_policy_version(stats_.policy_version);
      c.set_level(options_.env.level);
      c.set_env_seed(options_.seed);
    }
  } else {
    const rollout::RolloutBatch batch = collector_->Collect(*policy_, options_.chunk_steps, rng_, stats);
    rollout::ChunkOrigin origin;
    origin.run_id = options_.run_id;
    origin.actor_id = options_.actor_id;
    origin.actor_incarnation = options_.incarnation;
    origin.first_chunk_seq = next_seq_;
    origin.policy_version = stats_.policy_version;
    origin.task = options_.task;
    origin.level = options_.env.level;
    origin.env_seed = options_.seed;
    chunks = rollout::ChunksFromBatch(batch, origin);
  }
  // A refused send has blocked for the bus's max_blocking (10 s): the round's
  // other chunks would block as long each, with no credit reports and no stop
  // heard meanwhile, so they are counted as failed without trying.
  int steps = 0;
  bool refused = false;
  for (const auto& chunk : chunks) {
    steps += static_cast<int>(chunk.num_steps());
    if (!refused && sink_->Send(chunk)) {
      ++stats_.chunks_sent;
    } else {
      refused = true;
      ++stats_.chunks_failed;
    }
  }
  next_seq_ += chunks.size();
  return steps;
}

}  // namespace pse::actor
