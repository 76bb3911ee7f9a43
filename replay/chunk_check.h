// Validation of trajectory chunks arriving at the replay service: a chunk of
// another run or task, with arrays that do not match its declared sizes or the
// task's, with NaN or infinite values, or with out-of-range actions is
// rejected with a reason (counted by the service) instead of reaching a learner.
// Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "proto/config.pb.h"
#include "proto/trajectory.pb.h"
#include "sim/task_spec.h"

namespace pse::replay {

// What every chunk of a run must look like.
struct ChunkSpec {
  std::string run_id;
  proto::Task task = proto::TASK_UNSPECIFIED;
  int agents = 0, obs_dim = 0, state_dim = 0, action_dim = 0;
  int num_actions = 0;  // Discrete: indices must be in [0, num_actions); 0 = continuous.
  bool whole_episodes = false;  // Off-policy learners: no log-probs needed; each chunk one whole episode.
};

ChunkSpec ChunkSpecFor(const std::string& run_id, const sim::TaskSpec& task, bool whole_episodes = false);

// Why a chunk is rejected (the `reason` label of the service's drop counter).
namespace reject {
inline constexpr const char* kForeignRun = "foreign_run";
inline constexpr const char* kUnknownTask = "unknown_task";
inline constexpr const char* kBadShape = "bad_shape";
inline constexpr const char* kNonFinite = "non_finite";
inline constexpr const char* kBadAction = "bad_action";
inline constexpr const char* kNotAnEpisode = "not_an_episode";  // Off-policy: rollout::CheckEpisode refused it.
inline constexpr const char* kVersionAhead = "version_ahead";    // Acted with weights newer than the learner's.
inline constexpr const char* kDuplicate = "duplicate";            // Off-policy: an episode taken already.
}  // namespace reject

// A chunk acted with a policy version no learner has made yet: impossible
// when healthy (forged weights reached the actor). `learner_version` is the
// newest version the learner's requests carried, nullopt before the first;
// one version of slack covers a request overtaken by the chunks it caused.
bool VersionAhead(uint64_t chunk_version, std::optional<uint64_t> learner_version, std::string* detail);

// Empty if the chunk is acceptable; otherwise a reject:: reason, with a
// human-readable explanation in *detail.
std::string CheckChunk(const proto::TrajectoryChunk& chunk, const ChunkSpec& spec, std::string* detail);

// True if a chunk CheckChunk rejected for `reason` is of this run and task
// and its arrays match its num_steps (the checks run in that order).
bool StepsChecked(const std::string& reason);

}  // namespace pse::replay
