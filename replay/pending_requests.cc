#include "replay/pending_requests.h"

#include <algorithm>
#include <iterator>
#include <utility>

namespace pse::replay {

bool PendingRequests::Add(proto::SampleRequest request, Clock::time_point now) {
  if (request.request_id() != 0) {
    const auto served = served_.find(request.learner_id());
    // Heard later, the learner is still asking (its batch was lost) or it
    // restarted under the same id, counting from 1 again.
    const bool repeat = served != served_.end() && request.request_id() <= served->second.request_id &&
                        now - served->second.at <= silence_;
    if (repeat) {
      ++dropped_repeats_;
      return false;
    }
  }
  for (Waiting& waiting : queue_) {
    if (waiting.request.learner_id() == request.learner_id()) {
      waiting = {std::move(request), now};
      return true;
    }
  }
  queue_.push_back({std::move(request), now});
  return true;
}

void PendingRequests::DropSilent(Clock::time_point now) {
  const size_t before = queue_.size();
  queue_.erase(std::remove_if(queue_.begin(), queue_.end(), [&](const Waiting& w) { return now - w.heard > silence_; }),
               queue_.end());
  dropped_silent_ += before - queue_.size();
  for (auto it = served_.begin(); it != served_.end();) {  // Those can repeat no more.
    it = now - it->second.at > silence_ ? served_.erase(it) : std::next(it);
  }
}

void PendingRequests::PopFront(Clock::time_point now) {
  const proto::SampleRequest& served = queue_.front().request;
  if (served.request_id() != 0) {
    served_[served.learner_id()] = {served.request_id(), now};
  }
  queue_.pop_front();
}

}  // namespace pse::replay
