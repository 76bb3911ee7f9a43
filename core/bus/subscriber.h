// Receives protobuf messages of one type on one topic of the participant's run.
//
//   bus::Subscriber<proto::TrajectoryChunk> chunks(participant, bus::topics::kTrajectories);
//   for (auto& chunk : chunks.Take(std::chrono::milliseconds(100))) { ... }
//
// Samples of another run, of another type or that do not parse are dropped,
// logged once per cause and counted (pse_bus_dropped_total{topic,reason});
// Take never throws for bad input. Not thread-safe: one taking thread each.
#pragma once

#include <chrono>
#include <cstddef>
#include <optional>
#include <vector>

#include "core/bus/raw_endpoint.h"
#include "core/bus/topic.h"

namespace pse::bus {

template <typename Msg>
class Subscriber {
 public:
  Subscriber(Participant& participant, const Topic<Msg>& topic)
      : raw_(participant, topic.name, topic.profile, Msg::descriptor()->full_name()) {}

  // Waits up to `timeout` for messages; returns up to `max_messages` of them,
  // oldest first (empty on timeout).
  std::vector<Msg> Take(std::chrono::milliseconds timeout, size_t max_messages = 256) {
    std::vector<Msg> out;
    raw_.Take(timeout, max_messages, [&out](const uint8_t* data, size_t size) {
      Msg message;
      if (!message.ParseFromArray(data, static_cast<int>(size))) return false;
      out.push_back(std::move(message));
      return true;
    });
    return out;
  }

  // Like Take, but parses into one reused message and hands each to `handler`:
  // no allocation per message once buffers have grown (the hot-path form).
  // Returns the number of messages handled.
  template <typename Handler>
  size_t TakeEach(std::chrono::milliseconds timeout, size_t max_messages, Handler&& handler) {
    return raw_.Take(timeout, max_messages, [this, &handler](const uint8_t* data, size_t size) {
      if (!scratch_.ParseFromArray(data, static_cast<int>(size))) return false;
      handler(static_cast<const Msg&>(scratch_));
      return true;
    });
  }

  // Waits up to `timeout` for one message; the newest if several are waiting.
  std::optional<Msg> TakeLatest(std::chrono::milliseconds timeout) {
    std::vector<Msg> messages = Take(timeout);
    if (messages.empty()) return std::nullopt;
    return std::move(messages.back());
  }

  int publisher_count() const { return raw_.publisher_count(); }
  RawSubscriber& raw() { return raw_; }  // For a WaitSet (wait_set.h).

 private:
  RawSubscriber raw_;
  Msg scratch_;  // Reused by TakeEach; Clear() keeps repeated-field capacity.
};

}  // namespace pse::bus
