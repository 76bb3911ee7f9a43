// A weights topic in memory for loop tests: snapshots pushed onto `queue`
// come out of Poll() one at a time, oldest first.
#pragma once

#include <deque>
#include <optional>

#include "proto/weights.pb.h"
#include "rollout/weights_gate.h"

namespace pse::testing {

class QueuedWeights : public rollout::WeightsSource {
 public:
  std::optional<proto::WeightsSnapshot> Poll() override {
    if (queue.empty()) return std::nullopt;
    proto::WeightsSnapshot s = std::move(queue.front());
    queue.pop_front();
    return s;
  }
  std::deque<proto::WeightsSnapshot> queue;
};

}  // namespace pse::testing
