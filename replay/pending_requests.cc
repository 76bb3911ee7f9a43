#include "replay/pending_requests.h"

#include <utility>

namespace pse::replay {

void PendingRequests::Add(proto::SampleRequest request, Clock::time_point now) {
  for (size_t i = 0; i < queue_.size(); ++i) {
    if (queue_[i].learner_id() == request.learner_id()) {
      queue_[i] = std::move(request);
      heard_[i] = now;
      return;
    }
  }
  queue_.push_back(std::move(request));
  heard_.push_back(now);
}

size_t PendingRequests::DropSilent(Clock::time_point now) {
  size_t dropped = 0;
  for (size_t i = 0; i < queue_.size();) {
    if (now - heard_[i] > silence_) {
      queue_.erase(queue_.begin() + static_cast<std::ptrdiff_t>(i));
      heard_.erase(heard_.begin() + static_cast<std::ptrdiff_t>(i));
      ++dropped;
    } else {
      ++i;
    }
  }
  return dropped;
}

}  // namespace pse::replay
