#include "replay/onpolicy_server.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <utility>

#include "core/error.h"
#include "replay/request_check.h"

namespace pse::replay {

using std::chrono::milliseconds;

OnPolicyServer::OnPolicyServer(const proto::ExperimentConfig& config, const sim::TaskSpec& task, ReplayInbox* inbox,
                               ReplayOutbox* outbox, std::function<Clock::time_point()> now)
    : config_(config),
      spec_(ChunkSpecFor(config.run_id(), task)),
      inbox_(inbox),
      outbox_(outbox),
      now_(std::move(now)),
      buffer_(config.services().max_policy_lag(), config.services().replay_max_bytes()),
      credit_(CreditOptions{config.run_id(),
                            milliseconds(static_cast<int64_t>(1000 * config.services().actor_credit_timeout_s()))}),
      fresh_batches_(config.mappo().batch() == proto::MappoConfig::FRESH),
      batch_steps_(uint64_t{config.mappo().rollout_steps()} * config.env().num_envs()),
      next_credit_publish_(now_()),
      intake_(config.run_id(), outbox, /*table_capacity=*/std::nullopt) {
  if (inbox_ == nullptr || outbox_ == nullptr) throw Error("on-policy replay: null endpoint");
}

void OnPolicyServer::RunOnce() {
  // Chunks are always taken at once: a full KEEP_ALL reader would stall
  // Cyclone's delivery to the whole process, sample requests included.
  // Actors are paced by credit instead.
  inbox_->PollChunks(256, [this](const proto::TrajectoryChunk& c) { OnChunk(c); });
  const Clock::time_point now = now_();
  for (const auto& r : inbox_->PollCreditRequests()) credit_.OnRequest(r, now);
  intake_.Take(inbox_->PollRequests(), now, [this, now](const proto::SampleRequest& r) {
    learner_versions_.Heard(r.learner_id(), r.learner_version(), now);
  });
  Serve();
  PaceActors(now);
  const uint64_t full_before = stats_.buffer.dropped_full;
  stats_.buffer = buffer_.stats();
  if (full_before == 0 && stats_.buffer.dropped_full > 0) {
    spdlog::warn("replay: the FIFO reached services.replay_max_bytes ({} bytes); the oldest chunks are dropped "
                 "(pse_replay_dropped_total{{reason=\"full\"}})", config_.services().replay_max_bytes());
  }
  stats_.credit = credit_.stats(now);
  stats_.requests = intake_.unserved();
  stats_.ledger.dropped_stale = stats_.buffer.dropped_stale;
  stats_.ledger.dropped_full = stats_.buffer.dropped_full;
  stats_.ledger.queued = stats_.buffer.size_chunks;
}

void OnPolicyServer::OnChunk(const proto::TrajectoryChunk& c) {
  ++stats_.ledger.received;
  stats_.received_steps += c.num_steps();
  std::string detail;
  std::string reason = CheckChunk(c, spec_, &detail);
  // The actor's work arrived, trained on or not — unless the chunk is another
  // run's or its size is not its own (a forged num_steps would pay off its debt).
  if (reason.empty() || StepsChecked(reason)) credit_.OnChunk(c.actor_id(), c.actor_incarnation(), c.num_steps(), now_());
  if (reason.empty() && VersionAhead(c.policy_version(), learner_version(), &detail)) reason = reject::kVersionAhead;
  if (!reason.empty()) return Reject(c, reason, detail);
  buffer_.Insert(c, learner_version().value_or(0));  // Stale or oversized ones are counted by the buffer.
}

void OnPolicyServer::Reject(const proto::TrajectoryChunk& c, const std::string& reason, const std::string& detail) {
  ++stats_.ledger.rejected;
  stats_.rejected_steps += c.num_steps();
  if (stats_.rejected[reason]++ == 0) {
    spdlog::warn("replay: rejected a chunk from '{}' ({}): {}; further ones are only counted", c.actor_id(), reason, detail);
  }
}

void OnPolicyServer::Serve() {
  PendingRequests& pending = intake_.queue();
  while (!pending.empty()) {
    const proto::SampleRequest& request = pending.front();
    auto taken = buffer_.TakeBatch(request.min_steps(), learner_version().value_or(0), milliseconds(0), request.all_fresh());
    if (!taken) return;
    proto::SampleBatch batch;
    batch.set_run_id(config_.run_id());
    batch.set_learner_id(request.learner_id());
    batch.set_request_id(request.request_id());
    batch.set_dropped_stale(buffer_.stats().dropped_stale);
    for (auto& c : *taken) *batch.add_chunks() = std::move(c);
    if (!outbox_->SendBatch(batch)) {  // Those chunks are lost; the request stays and gets fresh ones.
      stats_.ledger.lost_unsent += static_cast<uint64_t>(batch.chunks_size());
      spdlog::warn("replay: a batch for '{}' timed out on the bus", request.learner_id());
      return;
    }
    stats_.ledger.served += static_cast<uint64_t>(batch.chunks_size());
    ++stats_.batches;
    pending.PopFront(now_());  // Stamped once sent: a send can block.
  }
}

void OnPolicyServer::PaceActors(Clock::time_point now) {
  // What waiting learners asked for, and prefetch_batches more (FRESH: a round of every actor each).
  uint64_t wanted = config_.services().prefetch_batches() * (fresh_batches_ ? credit_.FleetRoundSteps(now) : batch_steps_);
  const PendingRequests& pending = intake_.queue();
  for (size_t i = 0; i < pending.size(); ++i) wanted += pending.at(i).min_steps();
  if (!credit_.Plan(buffer_.stats().size_steps, wanted, now) && now < next_credit_publish_) return;
  proto::ActorCredit grants = credit_.Grants();
  grants.set_learner_version(learner_version().value_or(0));
  if (!outbox_->SendCredit(grants)) {
    ++stats_.credit_publish_failed;
    spdlog::warn("replay: publishing actor credit timed out; the next one makes it good");
  }
  next_credit_publish_ = now + milliseconds(1000);
}

}  // namespace pse::replay
