#include "replay/onpolicy_buffer.h"

namespace pse::replay {

bool OnPolicyBuffer::Insert(proto::TrajectoryChunk chunk, uint64_t learner_version) {
  const uint64_t size = chunk.ByteSizeLong();
  std::lock_guard<std::mutex> lock(mu_);
  if (Stale(chunk, learner_version)) {
    ++stats_.dropped_stale;
    stats_.dropped_stale_steps += chunk.num_steps();
    return false;
  }
  if (max_bytes_ > 0 && size > max_bytes_) {
    ++stats_.dropped_full;
    stats_.dropped_full_steps += chunk.num_steps();
    return false;
  }
  while (max_bytes_ > 0 && bytes_ + size > max_bytes_) {
    ++stats_.dropped_full;
    stats_.dropped_full_steps += chunks_.front().num_steps();
    PopFrontLocked();
  }
  steps_ += chunk.num_steps();
  bytes_ += size;
  chunks_.push_back(std::move(chunk));
  chunk_bytes_.push_back(size);
  ++stats_.inserted;
  stats_.inserted_steps += chunks_.back().num_steps();
  changed_.notify_all();
  return true;
}

void OnPolicyBuffer::PopFrontLocked() {
  steps_ -= chunks_.front().num_steps();
  bytes_ -= chunk_bytes_.front();
  chunks_.pop_front();
  chunk_bytes_.pop_front();
}

void OnPolicyBuffer::DropStaleLocked(uint64_t learner_version) {
  // Chunks arrive in roughly version order, but actors differ: scan them all.
  std::deque<proto::TrajectoryChunk> kept;
  std::deque<uint64_t> kept_bytes;
  for (size_t i = 0; i < chunks_.size(); ++i) {
    if (Stale(chunks_[i], learner_version)) {
      steps_ -= chunks_[i].num_steps();
      bytes_ -= chunk_bytes_[i];
      ++stats_.dropped_stale;
      stats_.dropped_stale_steps += chunks_[i].num_steps();
    } else {
      kept.push_back(std::move(chunks_[i]));
      kept_bytes.push_back(chunk_bytes_[i]);
    }
  }
  chunks_.swap(kept);
  chunk_bytes_.swap(kept_bytes);
}

std::optional<std::vector<proto::TrajectoryChunk>> OnPolicyBuffer::TakeBatch(uint32_t min_steps, uint64_t learner_version,
                                                                              std::chrono::milliseconds timeout,
                                                                              bool all_fresh) {
  std::unique_lock<std::mutex> lock(mu_);
  const bool ready = changed_.wait_for(lock, timeout, [&] {
    DropStaleLocked(learner_version);
    return closed_ || steps_ >= min_steps;
  });
  if (!ready || closed_) return std::nullopt;
  std::vector<proto::TrajectoryChunk> batch;
  uint64_t taken = 0;
  while ((all_fresh || taken < min_steps) && !chunks_.empty()) {
    taken += chunks_.front().num_steps();
    batch.push_back(std::move(chunks_.front()));
    steps_ -= batch.back().num_steps();
    bytes_ -= chunk_bytes_.front();
    chunks_.pop_front();
    chunk_bytes_.pop_front();
  }
  stats_.served_chunks += batch.size();
  stats_.served_steps += taken;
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
  s.size_bytes = bytes_;
  return s;
}

}  // namespace pse::replay
