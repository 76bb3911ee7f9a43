// What a replay server reads and writes, without the transport: the DDS
// service plugs the bus's topics in (replay_service.cc), tests plug fakes.
// No call waits for data for long (the bus's PollChunks pauses up to 5 ms
// until a chunk or a request arrives: the service loop's one sleep).
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "proto/replay.pb.h"
#include "proto/trajectory.pb.h"

namespace pse::replay {

class ReplayInbox {
 public:
  virtual ~ReplayInbox() = default;
  // Calls `each` on up to `max` trajectory chunks that arrived since the last call.
  virtual void PollChunks(size_t max, const std::function<void(const proto::TrajectoryChunk&)>& each) = 0;
  virtual std::vector<proto::SampleRequest> PollRequests() = 0;
  virtual std::vector<proto::CreditRequest> PollCreditRequests() = 0;  // On-policy actors' reports.
};

class ReplayOutbox {
 public:
  virtual ~ReplayOutbox() = default;
  // False if it could not be delivered (counted; the server goes on).
  virtual bool SendBatch(const proto::SampleBatch& batch) = 0;
  virtual bool SendCredit(const proto::ActorCredit& credit) = 0;
};

}  // namespace pse::replay
