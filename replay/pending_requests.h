// Sample requests waiting for data, one per learner: a learner's newer
// request (it re-sends every second while it waits) replaces its older one in
// place, and learners are served in the order they first asked, so several
// learner ranks can share one replay without starving each other. Two kinds
// of request are dropped, because a batch served to them would be lost:
// - one not re-sent for `silence`: its learner died or restarted (under a new
//   id, learner/learner_service.cc) — or is busy past it, and asks again;
// - a re-send of a request already served, heard within `silence` of the
//   serve: it crossed its batch on the bus (a learner that timed out asks
//   again under the same id), and the learner has moved on to its next request
//   by the time it would be served. One heard later is the learner still
//   asking: its batch was lost, and it is queued again (else it waits for good).
// Not thread-safe.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <string>

#include "proto/replay.pb.h"

namespace pse::replay {

// The sample requests a server did not serve, by why (both servers' stats).
struct UnservedRequests {
  uint64_t refused = 0;         // It cannot serve them (request_check.h).
  uint64_t dropped_silent = 0;  // Not re-sent for PendingRequests::kSilence: the learner died or restarted.
  uint64_t dropped_repeat = 0;  // Re-sent after they were served.
};

class PendingRequests {
 public:
  using Clock = std::chrono::steady_clock;
  // Learners re-send at least every second while they wait (learner/bus_batches.cc):
  // two missed in a row. A learner busy longer between asks (a rank held in a
  // group barrier) loses its place, and takes the back of the queue when it asks again.
  static constexpr std::chrono::seconds kSilence{2};
  explicit PendingRequests(Clock::duration silence = kSilence) : silence_(silence) {}

  // False if `request` repeats one already served (request ids count up per
  // learner from 1; 0, unset, is never taken for a repeat): not queued.
  // Only within `silence` of the serve: a learner still asking after that lost
  // its batch on the bus, or restarted under the same id.
  bool Add(proto::SampleRequest request, Clock::time_point now);
  // Drops the requests not re-sent for `silence` (and forgets the serves
  // older than that).
  void DropSilent(Clock::time_point now);

  bool empty() const { return queue_.empty(); }
  size_t size() const { return queue_.size(); }
  // The longest-waiting learner's newest request.
  const proto::SampleRequest& front() const { return queue_.front().request; }
  const proto::SampleRequest& at(size_t i) const { return queue_.at(i).request; }
  // The front request was served, `now` (once it is on the bus: a send can
  // block, and a re-send that crossed it is measured from then).
  void PopFront(Clock::time_point now);

  // Dropped so far, ever.
  uint64_t dropped_silent() const { return dropped_silent_; }
  uint64_t dropped_repeats() const { return dropped_repeats_; }

 private:
  struct Waiting {
    proto::SampleRequest request;
    Clock::time_point heard;  // When it was last sent.
  };
  std::deque<Waiting> queue_;
  struct Served {
    uint64_t request_id = 0;  // Last served…
    Clock::time_point at;     // …then.
  };
  std::map<std::string, Served> served_;  // By learner id, the last `silence`.
  Clock::duration silence_;
  uint64_t dropped_silent_ = 0;
  uint64_t dropped_repeats_ = 0;
};

}  // namespace pse::replay
