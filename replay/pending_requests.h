// Sample requests waiting for data, one per learner: a learner's newer
// request (it re-sends every second while it waits) replaces its older one in
// place, and learners are served in the order they first asked, so several
// learner ranks can share one replay without starving each other. A request
// not re-sent for `silence` is dropped: its learner died or restarted (under
// a new id), and a batch served to it would be lost. Not thread-safe.
#pragma once

#include <chrono>
#include <cstddef>
#include <deque>

#include "proto/replay.pb.h"

namespace pse::replay {

class PendingRequests {
 public:
  using Clock = std::chrono::steady_clock;
  // Learners re-send every second (learner/bus_batches.cc): three missed in a row.
  static constexpr std::chrono::seconds kSilence{3};
  explicit PendingRequests(Clock::duration silence = kSilence) : silence_(silence) {}

  void Add(proto::SampleRequest request, Clock::time_point now);
  // Drops the requests not re-sent for `silence`; returns how many.
  size_t DropSilent(Clock::time_point now);

  bool empty() const { return queue_.empty(); }
  size_t size() const { return queue_.size(); }
  // The longest-waiting learner's newest request.
  const proto::SampleRequest& front() const { return queue_.front(); }
  const proto::SampleRequest& at(size_t i) const { return queue_.at(i); }
  void PopFront() {
    queue_.pop_front();
    heard_.pop_front();
  }

 private:
  std::deque<proto::SampleRequest> queue_;
  std::deque<Clock::time_point> heard_;  // When each one was last sent.
  Clock::duration silence_;
};

}  // namespace pse::replay
