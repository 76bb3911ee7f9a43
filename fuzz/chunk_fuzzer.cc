// Bytes off pse_trajectories → TrajectoryChunk → the replay's check, then
// what a learner does with an accepted chunk: a chunk is either rejected with
// a reason or turns into a batch (on-policy) / passes the episode check
// (off-policy); nothing else may happen.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "proto/trajectory.pb.h"
#include "replay/chunk_check.h"
#include "rollout/chunks.h"
#include "rollout/episode_check.h"
#include "sim/task_specs.h"

namespace {

const pse::sim::TaskSpec& Spec(pse::proto::Task task) {
  static const pse::sim::TaskSpec navigation = pse::sim::MakeTaskSpec(pse::proto::NAVIGATION);
  static const pse::sim::TaskSpec formation = pse::sim::MakeTaskSpec(pse::proto::FORMATION_CHANGE);
  return task == pse::proto::FORMATION_CHANGE ? formation : navigation;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pse::proto::TrajectoryChunk chunk;
  if (!chunk.ParseFromArray(data, static_cast<int>(size))) return 0;
  const pse::sim::TaskSpec& spec = Spec(chunk.task());
  for (const bool whole_episodes : {false, true}) {
    std::string detail;
    const std::string reason = pse::replay::CheckChunk(chunk, pse::replay::ChunkSpecFor("fuzz", spec, whole_episodes), &detail);
    if (!reason.empty()) continue;
    try {
      if (whole_episodes) {
        pse::rollout::CheckEpisode(chunk, spec);
      } else {
        (void)pse::rollout::BatchFromChunks({chunk});
      }
    } catch (const pse::Error&) {
    }
  }
  return 0;
}
