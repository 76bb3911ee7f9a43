// Trajectory chunks with the sizes of real tasks and deterministic contents,
// for benchmarks and bus tests.
#pragma once

#include <cstdint>

#include "proto/trajectory.pb.h"

namespace pse::bench {

// Sizes of a formation-change chunk: 8 robots; global state 64 (per robot
// position, velocity, heading as a unit vector, goal); observation 8 (heading
// as a unit vector and three 2-D offsets, DESIGN.md §1); 2 wheel speeds; a saved
// sim state every 10 steps.
struct ChunkShape {
  uint32_t steps = 100;
  uint32_t agents = 8;
  uint32_t state_dim = 64;
  uint32_t obs_dim = 8;
  uint32_t action_dim = 2;
  uint32_t sim_state_every = 10;
  uint32_t sim_state_bytes = 8 * 13 * 8;  // Bodies × (pose, velocities) × double.
};

proto::TrajectoryChunk MakeChunk(const ChunkShape& shape, uint64_t seed, uint64_t chunk_seq);

}  // namespace pse::bench
