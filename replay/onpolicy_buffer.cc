#include "replay/onpolicy_buffer.h"

namespace pse::replay {

bool OnPolicyBuffer::Insert(proto::TrajectoryChunk chunk, uint64_t learner_version) {
  std::lock_guard<std::mutex> lock(mu_);
  if (Stale(chunk, learner_version)) {
    ++stats_.dropped_stale;
    return false;
  }
  steps_ += chunk.num_steps();
  chunks_.push_back(std::move(chunk));
  ++stats_.inserted;
  changed_.notify_all();
  return true;
}

void OnPolicyBuffer::DropStaleLocked(uint64_t learner_version) {
  for (auto it = chunks_.begin(); it != chunks_.end();) {
    if (Stale(*it, learner_version)) {
      steps_ -= it->num_steps();
      it = chunks_.erase(it);
      ++stats_.dropped_stale;
    } else {
      ++it;
    }
  }
}

std::optional<std::vector<proto::TrajectoryChunk>> OnPolicyBuffer::TakeBatch(uint32_t min_steps, uint64_t learner_version,
                                                                              std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  const bool ready = changed_.wait_for(lock, timeout, [&] {
    DropStaleLocked(learner_version);
    return closed_ || steps_ >= min_steps;
  });
  if (!ready || closed_) return std::nullopt;
  std::vector<proto::TrajectoryChunk> batch;
  uint64_t taken = 0;
  while (taken < min_steps && !chunks_.empty()) {
    taken += chunks_.front().num_steps();
    steps_ -= chunks_.front().num_steps();
    batch.push_back(std::move(chunks_.front()));
    chunks_.pop_front();
  }
  stats_.served_chunks += batch.size();
  return batch;
}

void OnPolicyBuffer::Close() {
  std::lock_guard<std::mutex> lock(mu_);
  closed_ = true;
  changed_.notify_all();
}

OnPolicyStats OnPolicyBuffer::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  OnPolicyStats s = stats_;
  s.size_chunks = chunks_.size();
  s.size_steps = steps_;
  return s;
}

}  // namespace pse::replay
