#include "replay/pending_requests.h"

#include <utility>

namespace pse::replay {

void PendingRequests::Add(proto::SampleRequest request) {
  for (proto::SampleRequest& waiting : queue_) {
    if (waiting.learner_id() == request.learner_id()) {
      waiting = std::move(request);
      return;
    }
  }
  queue_.push_back(std::move(request));
}

}  // namespace pse::replay
