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
// A loadable one-hidden-layer actor whose output is the constant `head_bias`
// (zero weights): a uniform policy when discrete, a fixed mean otherwise.
// Only the shapes and that constant matter.
proto::WeightsSnapshot ConstantPolicyWeights(uint64_t version, int obs_dim, int action_dim = 5, bool discrete = true,
                                             float head_bias = 0.f);

}  // namespace pse::testing
