#include "replay/offpolicy_table.h"

#include "core/error.h"

namespace pse::replay {

OffPolicyTable::OffPolicyTable(size_t capacity, const RateLimiterOptions& limiter, uint64_t seed, size_t max_bytes)
    : capacity_(capacity), max_bytes_(max_bytes), limiter_(limiter), rng_(seed) {
  if (capacity == 0 || limiter.samples_per_insert <= 0 || limiter.tolerance < 0) {
    throw Error("replay: table capacity, samples_per_insert and tolerance must be positive");
  }
}

bool OffPolicyTable::Insert(proto::TrajectoryChunk chunk, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  if (!changed_.wait_for(lock, timeout, [&] { return closed_ || CanInsert(); }) || closed_) return false;
  const size_t size = chunk.ByteSizeLong();
  items_.push_back(std::move(chunk));
  item_bytes_.push_back(size);
  bytes_ += size;
  // FIFO eviction by either bound; the newest item always stays.
  while (items_.size() > 1 && (items_.size() > capacity_ || (max_bytes_ > 0 && bytes_ > max_bytes_))) {
    bytes_ -= item_bytes_.front();
    items_.pop_front();
    item_bytes_.pop_front();
    ++evicted_;
  }
  ++inserts_;
  changed_.notify_all();
  return true;
}

std::optional<std::vector<proto::TrajectoryChunk>> OffPolicyTable::Sample(size_t n, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  if (!changed_.wait_for(lock, timeout, [&] { return closed_ || CanSample(n); }) || closed_) return std::nullopt;
  std::uniform_int_distribution<size_t> pick(0, items_.size() - 1);
  std::vector<proto::TrajectoryChunk> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(items_[pick(rng_)]);
  samples_ += n;
  changed_.notify_all();
  return out;
}

void OffPolicyTable::Close() {
  std::lock_guard<std::mutex> lock(mu_);
  closed_ = true;
  changed_.notify_all();
}

size_t OffPolicyTable::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return items_.size();
}

size_t OffPolicyTable::bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_;
}

uint64_t OffPolicyTable::evicted() const {
  std::lock_guard<std::mutex> lock(mu_);
  return evicted_;
}

uint64_t OffPolicyTable::inserts() const {
  std::lock_guard<std::mutex> lock(mu_);
  return inserts_;
}

uint64_t OffPolicyTable::samples() const {
  std::lock_guard<std::mutex> lock(mu_);
  return samples_;
}

}  // namespace pse::replay
