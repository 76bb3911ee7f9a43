#include "replay/offpolicy_server.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <functional>
#include <string>
#include <utility>

#include "core/error.h"
#include "replay/request_check.h"
#include "rollout/episode_check.h"

namespace pse::replay {
namespace {

using std::chrono::milliseconds;

RateLimiterOptions LimiterFor(size_t batch_size) {
  RateLimiterOptions limiter;
  limiter.samples_per_insert = double(batch_size);  // One update per inserted episode (supplement Table 2).
  limiter.tolerance = double(batch_size) * 64;      // About 64 updates or episodes of slack either way.
  limiter.min_size = batch_size;
  return limiter;
}

}  // namespace

OffPolicyServer::OffPolicyServer(const proto::ExperimentConfig& config, const sim::TaskSpec& task, ReplayInbox* inbox,
                                 ReplayOutbox* outbox, TableCheckpoints* checkpoints,
                                 std::function<Clock::time_point()> now)
    : config_(config),
      task_(task),
      spec_(ChunkSpecFor(config.run_id(), task, /*whole_episodes=*/true)),
      inbox_(inbox),
      outbox_(outbox),
      checkpoints_(checkpoints),
      now_(std::move(now)),
      batch_size_(std::max(1u, config.off_policy().batch_episodes())),
      limiter_(LimiterFor(batch_size_)),
      table_(std::max<size_t>(config.off_policy().buffer_episodes(), batch_size_), limiter_, config.seed() * 6151u + 5,
             static_cast<size_t>(config.off_policy().buffer_bytes())),
      queue_bound_(4 * batch_size_ + 256),
      intake_(config.run_id(), outbox, table_.capacity()) {
  if (inbox_ == nullptr || outbox_ == nullptr) throw Error("off-policy replay: null endpoint");
  if (checkpoints_ == nullptr) return;
  const TableCheckpoints::Restored restored = checkpoints_->Restore(&table_, [this](const proto::TrajectoryChunk& c) {
    std::string detail;
    const std::string reason = Refusal(c, &detail);
    if (!reason.empty()) Reject(reason, c.actor_id(), "in the saved table: " + detail);
    return reason.empty() && Remember(c);
  });
  // The ledger's restored: what the table holds after the restore (a save
  // larger than today's bounds loses its oldest); saved episodes refused are
  // counted by reason, not as episodes this replay received.
  stats_.restored = restored.episodes;
  stats_.ledger.restored = table_.size();
  evicted_before_ = table_.evicted();
}

bool OffPolicyServer::Remember(const proto::TrajectoryChunk& c) {
  const uint64_t key = std::hash<std::string>{}(c.SerializeAsString());
  if (!taken_.insert(key).second) return false;
  taken_order_.push_back(key);
  if (taken_order_.size() > 2 * table_.capacity() + queue_bound_) {
    taken_.erase(taken_order_.front());
    taken_order_.pop_front();
  }
  return true;
}

void OffPolicyServer::RunOnce() {
  inbox_->PollChunks(256, [this](const proto::TrajectoryChunk& c) { OnChunk(c); });
  InsertWaiting();
  const auto now = now_();
  intake_.Take(inbox_->PollRequests(), now, [this](const proto::SampleRequest& r) {
    learner_version_ = std::max(learner_version_.value_or(0), r.learner_version());
  });
  Serve();
  if (checkpoints_ != nullptr) {
    checkpoints_->MaybeSave(table_);
    stats_.saves = checkpoints_->stats();
  }
  stats_.evicted = table_.evicted() - evicted_before_;
  stats_.size = table_.size();
  stats_.requests = intake_.unserved();
  stats_.ledger.evicted = stats_.evicted;
  stats_.ledger.stored = stats_.size;
  stats_.ledger.waiting = waiting_.size();
  stats_.ledger.overflow = stats_.limiter_overflow;
  stats_.bytes = table_.bytes();
  stats_.size_steps = stats_.inserted == 0 ? 0.0 : double(stats_.size) * double(stats_.inserted_steps) / double(stats_.inserted);
}

void OffPolicyServer::Reject(const std::string& reason, const std::string& from, const std::string& detail) {
  if (stats_.rejected[reason]++ == 0) {
    spdlog::warn("replay: rejected a chunk from '{}' ({}): {}; further ones are only counted", from, reason, detail);
  }
}

std::string OffPolicyServer::Refusal(const proto::TrajectoryChunk& c, std::string* detail) const {
  const std::string reason = CheckChunk(c, spec_, detail);
  if (!reason.empty()) return reason;
  if (VersionAhead(c.policy_version(), learner_version_, detail)) return reject::kVersionAhead;
  try {
    rollout::CheckEpisode(c, task_);
  } catch (const Error& e) {
    *detail = e.what();
    return reject::kNotAnEpisode;
  }
  return "";
}

void OffPolicyServer::OnChunk(const proto::TrajectoryChunk& c) {
  ++stats_.ledger.received;
  std::string detail;
  const std::string reason = Refusal(c, &detail);
  if (!reason.empty()) {
    ++stats_.ledger.rejected;
    return Reject(reason, c.actor_id(), detail);
  }
  if (!Remember(c)) {
    ++stats_.ledger.duplicate;
    return Reject(reject::kDuplicate, c.actor_id(), "the table holds or took this episode already");
  }
  waiting_.push_back(c);
  if (waiting_.size() > queue_bound_) {  // The learner is far behind: keep the newest.
    waiting_.pop_front();
    ++stats_.limiter_overflow;
  }
}

void OffPolicyServer::InsertWaiting() {
  while (!waiting_.empty()) {
    const uint64_t steps = waiting_.front().num_steps();
    if (!table_.Insert(waiting_.front(), milliseconds(0))) {
      ++stats_.insert_waits;
      return;
    }
    waiting_.pop_front();
    ++stats_.inserted;
    stats_.inserted_steps += steps;
  }
}

void OffPolicyServer::Serve() {
  PendingRequests& pending = intake_.queue();
  while (!pending.empty()) {
    const proto::SampleRequest& request = pending.front();
    proto::SampleBatch batch;
    batch.set_run_id(config_.run_id());
    batch.set_learner_id(request.learner_id());
    batch.set_request_id(request.request_id());
    const size_t n = request.episodes();
    std::optional<std::vector<proto::TrajectoryChunk>> sampled;
    if ((sampled = table_.Sample(n, milliseconds(0)))) {  // RequestRefusal turned away what cannot be served.
      for (auto& c : *sampled) *batch.add_chunks() = std::move(c);
    } else {
      const std::string key = request.learner_id() + "/" + std::to_string(request.request_id());
      if (waits_counted_for_ != key && table_.size() >= limiter_.min_size) ++stats_.sample_waits;
      waits_counted_for_ = key;
      return;  // The limiter holds samples until more is inserted.
    }
    batch.set_inserted_steps(stats_.inserted_steps);
    if (!outbox_->SendBatch(batch)) {
      spdlog::warn("replay: a batch for '{}' timed out on the bus", request.learner_id());
      return;
    }
    stats_.served += static_cast<uint64_t>(batch.chunks_size());
    ++stats_.batches;
    pending.PopFront(now_());  // Stamped once sent: a send can block.
  }
}

}  // namespace pse::replay
