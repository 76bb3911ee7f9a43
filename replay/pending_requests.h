// Sample requests waiting for data, one per learner: a learner's newer
// request (it re-sends every second, and after a restart) replaces its older
// one in place, and learners are served in the order they first asked, so
// several learner ranks can share one replay without starving each other.
// Not thread-safe.
#pragma once

#include <cstddef>
#include <deque>

#include "proto/replay.pb.h"

namespace pse::replay {

class PendingRequests {
 public:
  void Add(proto::SampleRequest request);

  bool empty() const { return queue_.empty(); }
  size_t size() const { return queue_.size(); }
  // The longest-waiting learner's newest request.
  const proto::SampleRequest& front() const { return queue_.front(); }
  const proto::SampleRequest& at(size_t i) const { return queue_.at(i); }
  void PopFront() { queue_.pop_front(); }

 private:
  std::deque<proto::SampleRequest> queue_;
};

}  // namespace pse::replay
