// Whether a policy's weights can act in a task: what evaluation, actors and
// robots' policy nodes check before they drive (no simulator needed).
#pragma once

#include "proto/weights.pb.h"
#include "sim/task_spec.h"

namespace pse::rollout {

// Throws pse::Error naming the mismatch if the policy cannot act in the task
// (observation size or layout, action size or kind, number of agents).
void CheckPolicyFitsTask(const proto::ModelSpec& policy, const sim::TaskSpec& task);

}  // namespace pse::rollout
