// The learner's BatchSource on the bus: each call sends a SampleRequest
// (learner id, a new request id, the learner's version) and waits for the
// replay's SampleBatch with the same ids, ignoring other learners' and stale
// ones. The request is re-sent every second while it waits: a replay may have
// restarted and lost it. A call that timed out leaves its request standing:
// the next call asking for the same keeps its id, so a batch the replay sent
// just after the timeout is taken, not dropped as another request's. A
// refusal (SampleBatch.error: a replay started with another algorithm's
// config, replay/request_check.h) throws RequestRefused with the replay's
// reason. Not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/bus/participant.h"
#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "learner/learner_endpoints.h"
#include "proto/replay.pb.h"

namespace pse::learner {

class BusBatches : public BatchSource {
 public:
  // all_fresh: mappo.batch FRESH, every fresh chunk the replay holds.
  BusBatches(bus::Participant& participant, std::string learner_id, bool all_fresh);

  std::optional<std::vector<proto::TrajectoryChunk>> Next(uint32_t min_steps, uint64_t learner_version,
                                                          std::chrono::milliseconds timeout) override;
  std::optional<Episodes> SampleEpisodes(uint32_t episodes, uint64_t learner_version,
                                         std::chrono::milliseconds timeout) override;

 private:
  std::optional<proto::SampleBatch> Ask(proto::SampleRequest request, uint64_t learner_version,
                                        std::chrono::milliseconds timeout);

  std::string id_;
  bool all_fresh_;
  uint64_t request_id_ = 0;
  std::optional<proto::SampleRequest> unanswered_;  // Sent, timed out, no batch yet.
  bus::Publisher<proto::SampleRequest> requests_;
  bus::Subscriber<proto::SampleBatch> batches_;
};

}  // namespace pse::learner
