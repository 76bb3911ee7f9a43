// The replay service's store for off-policy learners (QMIX, MADDPG): a bounded
// table of chunks (oldest evicted first), sampled uniformly, guarded by a
// samples-per-insert rate limiter in the style of Reverb's: sampling waits
// while it would run more than `tolerance` samples ahead of
// samples_per_insert × inserts, and inserting waits while it would run that
// far behind — so neither actors nor learners outrun the ratio. Before
// `min_size` items nothing is sampled. Bounded in items and in bytes
// (serialised size): the oldest are evicted. Thread-safe; Close() wakes all
// waiters.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <vector>

#include "proto/replay.pb.h"
#include "proto/trajectory.pb.h"

namespace pse::replay {

struct RateLimiterOptions {
  double samples_per_insert = 4.0;
  double tolerance = 64.0;  // Samples the ratio may drift either way.
  size_t min_size = 1;      // Items before the first sample.
};

class OffPolicyTable {
 public:
  // max_bytes = 0: no byte bound.
  OffPolicyTable(size_t capacity, const RateLimiterOptions& limiter, uint64_t seed, size_t max_bytes = 0);

  // Waits up to `timeout` for the limiter; false on timeout or after Close().
  bool Insert(proto::TrajectoryChunk chunk, std::chrono::milliseconds timeout);

  // `n` chunks drawn uniformly with replacement; nullopt on timeout or Close().
  std::optional<std::vector<proto::TrajectoryChunk>> Sample(size_t n, std::chrono::milliseconds timeout);

  // The table as saved to disk (replay/table_checkpoint.h): its items, oldest
  // first, and the limiter's counts.
  void SaveTo(proto::ReplayTableCheckpoint* out) const;
  // Takes the saved items that `accept` passes, oldest first and within the
  // bounds, and the saved counts; returns how many items it took. For a new
  // table, before any insert.
  size_t Restore(const proto::ReplayTableCheckpoint& saved,
                 const std::function<bool(const proto::TrajectoryChunk&)>& accept);

  void Close();
  size_t size() const;
  size_t bytes() const;      // Serialised size of what is stored.
  size_t capacity() const { return capacity_; }
  uint64_t inserts() const;
  uint64_t samples() const;
  uint64_t evicted() const;  // Items pushed out by either bound.

 private:
  // Distance from the target: > 0 when sampling is ahead of the ratio.
  double Excess(double extra_samples, double extra_inserts) const {
    return (samples_ + extra_samples) - limiter_.samples_per_insert * (inserts_ + extra_inserts);
  }
  bool CanSample(size_t n) const {
    return items_.size() >= limiter_.min_size && Excess(double(n), 0) <= limiter_.tolerance;
  }
  bool CanInsert() const { return items_.size() < limiter_.min_size || Excess(0, 1) >= -limiter_.tolerance; }
  void PushLocked(proto::TrajectoryChunk chunk);  // Stores, then evicts to the bounds.

  const size_t capacity_, max_bytes_;
  const RateLimiterOptions limiter_;
  mutable std::mutex mu_;
  std::condition_variable changed_;
  std::deque<proto::TrajectoryChunk> items_;
  std::deque<size_t> item_bytes_;
  size_t bytes_ = 0;
  uint64_t evicted_ = 0;
  std::mt19937_64 rng_;
  uint64_t inserts_ = 0, samples_ = 0;
  bool closed_ = false;
};

}  // namespace pse::replay
