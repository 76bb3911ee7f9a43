// The symmetry group acting on a saved simulator state: g·s for restoring the
// transformed side of a paired rollout. Generic over tasks: bodies rotate
// about the arena centre (the origin) and agent robots (bodies 0..N−1) are
// permuted; task points transform through the task's points layout. Quarter
// turns are exact in float, so restore(g·s) is exactly the rotated world.
#pragma once

#include "proto/sim_state.pb.h"
#include "sim/task.h"
#include "symmetry/group.h"

namespace pse::sim {

proto::SimStateData TransformSimState(const TaskSpec& spec, const symmetry::GroupElement& g,
                                      const proto::SimStateData& state);

}  // namespace pse::sim
