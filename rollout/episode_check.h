// Whether a trajectory chunk is one whole episode of a task, as off-policy
// learners need it (rollout/episodes.h makes them): the replay service checks
// every incoming one and the learners every batch. Needs only the task's spec
// (sim/task_specs.h), no world. Pure; thread-safe.
#pragma once

#include "proto/trajectory.pb.h"
#include "sim/task_spec.h"

namespace pse::rollout {

// Throws pse::Error naming what is wrong if `episode` is not one whole
// episode of `spec`'s task: sizes, missing final observations or team
// rewards, a non-finite value, or a step after the end.
void CheckEpisode(const proto::TrajectoryChunk& episode, const sim::TaskSpec& spec);

}  // namespace pse::rollout
