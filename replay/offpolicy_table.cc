#include "replay/offpolicy_table.h"

#include <algorithm>
#include <utility>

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
  PushLocked(std::move(chunk));
  ++inserts_;
  changed_.notify_all();
  return true;
}

void OffPolicyTable::PushLocked(proto::TrajectoryChunk chunk) {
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
}

void OffPolicyTable::SaveTo(proto::ReplayTableCheckpoint* out) const {
  std::lock_guard<std::mutex> lock(mu_);
  out->clear_episodes();
  out->mutable_episodes()->Reserve(static_cast<int>(items_.size()));
  for (const proto::TrajectoryChunk& c : items_) *out->add_episodes() = c;
  out->set_inserts(inserts_);
  out->set_samples(samples_);
  out->set_evicted(evicted_);
}

size_t OffPolicyTable::Restore(const proto::ReplayTableCheckpoint& saved,
                               const std::function<bool(const proto::TrajectoryChunk&)>& accept) {
  std::lock_guard<std::mutex> lock(mu_);
  size_t taken = 0;
  for (const proto::TrajectoryChunk& c : saved.episodes()) {
    if (!accept(c)) continue;
    PushLocked(c);
    ++taken;
  }
  inserts_ = std::max<uint64_t>(saved.inserts(), taken);
  samples_ = saved.samples();
  changed_.notify_all();
  return taken;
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
