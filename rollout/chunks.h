// Between the rollout batches the learner trains on and the trajectory chunks
// that travel from actors through the replay service: one chunk per
// environment of a batch, and a batch again from chunks of equal length.
// Pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "rollout/rollout.h"
#include "proto/trajectory.pb.h"

namespace pse::rollout {

// What a chunk says about where it came from.
struct ChunkOrigin {
  std::string run_id;
  std::string actor_id;
  uint64_t actor_incarnation = 0;
  uint64_t first_chunk_seq = 0;  // Chunk e gets first_chunk_seq + e.
  uint64_t policy_version = 0;
  proto::Task task = proto::TASK_UNSPECIFIED;
  double level = 0;
  uint64_t env_seed = 0;
};

std::vector<proto::TrajectoryChunk> ChunksFromBatch(const RolloutBatch& batch, const ChunkOrigin& origin);

// Throws pse::Error if the chunks differ in length or sizes, or lack next_state.
RolloutBatch BatchFromChunks(const std::vector<proto::TrajectoryChunk>& chunks);

}  // namespace pse::rollout
