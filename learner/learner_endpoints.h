// What the learner loop reads and writes, without the transport: batches
// from the replay, weights out to actors, symmetry estimates in. The DDS
// service plugs the bus's topics in (learner_service.cc, bus_batches.h);
// tests plug fakes. LibTorch-free.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/error.h"
#include "proto/symmetry.pb.h"
#include "proto/trajectory.pb.h"
#include "proto/weights.pb.h"

namespace pse::learner {

// The replay refused a request: it serves another algorithm's learner, or the
// request asks for what its table cannot hold. A config mismatch that no retry
// mends: the learner service stops on it.
class RequestRefused : public Error {
 public:
  using Error::Error;
};

class BatchSource {
 public:
  virtual ~BatchSource() = default;
  // Chunks adding up to at least `min_steps` env steps for a learner at
  // `learner_version`, or nullopt after `timeout`. Throws RequestRefused if
  // the replay refuses the request.
  virtual std::optional<std::vector<proto::TrajectoryChunk>> Next(uint32_t min_steps, uint64_t learner_version,
                                                                  std::chrono::milliseconds timeout) = 0;

  // Off-policy: `episodes` whole episodes sampled from the replay table, and
  // the env steps the table has taken so far (the exploration schedule's
  // clock), or nullopt after `timeout`. Throws RequestRefused if the replay
  // refuses the request.
  struct Episodes {
    std::vector<proto::TrajectoryChunk> chunks;
    uint64_t inserted_steps = 0;
  };
  virtual std::optional<Episodes> SampleEpisodes(uint32_t episodes, uint64_t learner_version,
                                                 std::chrono::milliseconds timeout);
};

class WeightsSink {
 public:
  virtual ~WeightsSink() = default;
  virtual bool Publish(const proto::WeightsSnapshot& weights) = 0;
};

class SymmetryFeed {
 public:
  virtual ~SymmetryFeed() = default;
  // The newest estimate that arrived since the last call, if any; never blocks.
  virtual std::optional<proto::SymmetryEstimate> Poll() = 0;
};

}  // namespace pse::learner
