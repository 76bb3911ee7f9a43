// Envelope-level publisher and subscriber of one topic: bytes in, bytes out.
//
// Publisher<Msg> and Subscriber<Msg> (publisher.h, subscriber.h) are the typed
// API built on these; tools that must write malformed samples on purpose (tests,
// fault injection) and the bus benchmark use them directly.
// Construction throws pse::Error. One thread per endpoint at a time.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "core/bus/participant.h"
#include "core/bus/qos.h"

namespace pse::bus {

// One sample as it travels: who it is for, what it is, the bytes.
struct EnvelopeView {
  std::string_view run_id;
  std::string_view type_name;
  const uint8_t* payload = nullptr;
  size_t size = 0;
};

class RawPublisher {
 public:
  RawPublisher(Participant& participant, std::string_view topic, QosProfile profile);
  ~RawPublisher();
  RawPublisher(const RawPublisher&) = delete;
  RawPublisher& operator=(const RawPublisher&) = delete;

  // Writes one sample. Returns false if a full stream kept blocking past the
  // bus's max_blocking time (the sample was not sent; counted as a timeout).
  [[nodiscard]] bool Write(const EnvelopeView& sample);

  // Waits until at least `count` matching readers are known, or the timeout.
  bool WaitForSubscribers(int count, std::chrono::milliseconds timeout) const;

  const std::string& topic() const { return topic_; }

 private:
  Participant& participant_;
  std::string topic_;
  int32_t topic_entity_ = 0;
  int32_t writer_ = 0;
};

class WaitSet;

class RawSubscriber {
 public:
  // Receives samples whose envelope names `type_name` and the participant's run.
  RawSubscriber(Participant& participant, std::string_view topic, QosProfile profile,
                std::string_view type_name);
  ~RawSubscriber();
  RawSubscriber(const RawSubscriber&) = delete;
  RawSubscriber& operator=(const RawSubscriber&) = delete;

  // Called with each accepted payload; returns false if the payload does not
  // parse (the sample is then counted as a parse_error drop).
  using PayloadHandler = std::function<bool(const uint8_t* data, size_t size)>;

  // Waits up to `timeout` for samples, then takes at most `max_samples`,
  // handing each accepted one to `handler`. Returns the number handled
  // successfully. Foreign, mistyped and unparsable samples are dropped and
  // counted in the participant's BusStats.
  size_t Take(std::chrono::milliseconds timeout, size_t max_samples, const PayloadHandler& handler);

  // Matching writers known now.
  int publisher_count() const;

  const std::string& topic() const { return topic_; }

 private:
  friend class WaitSet;  // Attaches read_condition_ to a set waiting on several topics (wait_set.h).
  bool Wait(std::chrono::milliseconds timeout);

  Participant& participant_;
  std::string topic_;
  std::string type_name_;
  int32_t topic_entity_ = 0;
  int32_t reader_ = 0;
  int32_t read_condition_ = 0;
  int32_t waitset_ = 0;
};

}  // namespace pse::bus
