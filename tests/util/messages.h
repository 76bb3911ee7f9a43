// Filled-in example messages of every topic type, for bus tests.
#pragma once

#include <cstddef>
#include <cstdint>

#include "proto/replay.pb.h"
#include "proto/symmetry.pb.h"
#include "proto/trajectory.pb.h"
#include "proto/weights.pb.h"

namespace pse::testing {

proto::TrajectoryChunk ExampleChunk(uint64_t seq);
proto::SampleRequest ExampleSampleRequest(uint64_t seq);
proto::SampleBatch ExampleSampleBatch(uint64_t seq);
proto::SymmetryEstimate ExampleSymmetryEstimate(uint64_t seq);
// A snapshot whose tensors add up to about `bytes` bytes of float data.
proto::WeightsSnapshot ExampleWeights(uint64_t version, size_t bytes = 4096);

}  // namespace pse::testing
