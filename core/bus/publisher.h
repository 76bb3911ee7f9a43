// Publishes protobuf messages of one type on one topic of the participant's run.
//
//   bus::Publisher<proto::WeightsSnapshot> weights(participant, bus::topics::kWeights);
//   weights.Publish(snapshot);
//
// Construction throws pse::Error. Not thread-safe: one publishing thread each.
#pragma once

#include <chrono>
#include <string>

#include "core/bus/raw_endpoint.h"
#include "core/bus/topic.h"

namespace pse::bus {

template <typename Msg>
class Publisher {
 public:
  Publisher(Participant& participant, const Topic<Msg>& topic)
      : participant_(participant), raw_(participant, topic.name, topic.profile) {}

  // Serialises and writes `message`. Returns false if a full stream kept the
  // writer blocked past the bus's max_blocking time (nothing was sent).
  [[nodiscard]] bool Publish(const Msg& message) {
    buffer_.clear();
    message.SerializeToString(&buffer_);
    return raw_.Write(EnvelopeView{participant_.options().run_id, Msg::descriptor()->full_name(),
                                   reinterpret_cast<const uint8_t*>(buffer_.data()),
                                   buffer_.size()});
  }

  bool WaitForSubscribers(int count, std::chrono::milliseconds timeout) const {
    return raw_.WaitForSubscribers(count, timeout);
  }

 private:
  Participant& participant_;
  RawPublisher raw_;
  std::string buffer_;  // Reused between messages.
};

}  // namespace pse::bus
