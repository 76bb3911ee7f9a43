// The replay service's store for on-policy learners: a FIFO of fresh chunks.
// A chunk produced by a policy more than `max_policy_lag` versions behind the
// learner is dropped (and counted) when it arrives or when a batch is taken.
// The FIFO is bounded in bytes (serialised size): a chunk that would pass the
// bound pushes out the oldest ones, counted as dropped_full. It never blocks
// the writer: on-policy data only ages while it waits, and the replay's one
// loop that inserts also serves the learners' requests. Accepted data is never
// lost otherwise. Thread-safe; Close() wakes waiters.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <vector>

#include "proto/trajectory.pb.h"

namespace pse::replay {

struct OnPolicyStats {
  uint64_t inserted = 0;
  uint64_t dropped_stale = 0;
  uint64_t dropped_full = 0;  // Pushed out by the byte bound (or alone larger than it).
  uint64_t served_chunks = 0;
  // The same in env steps: what the actors' work came to.
  uint64_t inserted_steps = 0;
  uint64_t dropped_stale_steps = 0;
  uint64_t dropped_full_steps = 0;
  uint64_t served_steps = 0;
  uint64_t size_chunks = 0;  // Now.
  uint64_t size_steps = 0;   // Now.
  uint64_t size_bytes = 0;   // Now.
};

class OnPolicyBuffer {
 public:
  // max_bytes = 0: no byte bound.
  explicit OnPolicyBuffer(uint32_t max_policy_lag, uint64_t max_bytes = 0)
      : max_lag_(max_policy_lag), max_bytes_(max_bytes) {}

  // Stores a validated chunk (false if it was already stale for
  // `learner_version`, or alone larger than the byte bound).
  bool Insert(proto::TrajectoryChunk chunk, uint64_t learner_version);

  // Waits up to `timeout` until the fresh chunks add up to at least `min_steps`
  // environment steps, then takes the oldest ones that do (all of them if
  // `all_fresh`), in arrival order. nullopt on timeout or after Close().
  std::optional<std::vector<proto::TrajectoryChunk>> TakeBatch(uint32_t min_steps, uint64_t learner_version,
                                                               std::chrono::milliseconds timeout, bool all_fresh = false);

  void Close();
  OnPolicyStats stats() const;

 private:
  bool Stale(const proto::TrajectoryChunk& c, uint64_t learner_version) const {
    return c.policy_version() + max_lag_ < learner_version;
  }
  void DropStaleLocked(uint64_t learner_version);
  void PopFrontLocked();

  const uint32_t max_lag_;
  const uint64_t max_bytes_;
  mutable std::mutex mu_;
  std::condition_variable changed_;
  std::deque<proto::TrajectoryChunk> chunks_;
  std::deque<uint64_t> chunk_bytes_;  // Beside chunks_.
  uint64_t steps_ = 0;
  uint64_t bytes_ = 0;
  bool closed_ = false;
  OnPolicyStats stats_;
};

}  // namespace pse::replay
