// Waits on several subscribers at once: a loop that serves more than one
// topic sleeps until any of them has data, not on one reader with a timeout
// that the others must wait out (the replay's sample requests waited behind
// its chunk reader's pause).
//
//   bus::WaitSet any(participant);
//   any.Add(chunks);
//   any.Add(requests);
//   any.Wait(std::chrono::milliseconds(5));  // Then Take(0) from each.
//
// The subscribers must outlive the set. One thread waits at a time.
#pragma once

#include <chrono>
#include <cstdint>

#include "core/bus/participant.h"
#include "core/bus/raw_endpoint.h"
#include "core/bus/subscriber.h"

namespace pse::bus {

class WaitSet {
 public:
  explicit WaitSet(Participant& participant);
  ~WaitSet();
  WaitSet(const WaitSet&) = delete;
  WaitSet& operator=(const WaitSet&) = delete;

  template <typename Msg>
  void Add(Subscriber<Msg>& subscriber) {
    Add(subscriber.raw());
  }
  void Add(RawSubscriber& subscriber);  // Throws pse::Error if Cyclone refuses.

  // True as soon as any added subscriber holds a sample; false after `timeout`.
  bool Wait(std::chrono::milliseconds timeout);

 private:
  int32_t waitset_ = 0;
};

}  // namespace pse::bus
