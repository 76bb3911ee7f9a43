// The replay service for off-policy learners (QMIX, MADDPG): actors' whole
// episodes go into the OffPolicyTable (bounded in episodes and bytes, FIFO),
// learners' SampleRequests for N episodes are answered with N uniformly
// sampled ones, and the samples-per-insert limiter keeps both sides in step:
// episodes the limiter holds back wait in a bounded queue (then the oldest
// are dropped, counted), requests it holds back wait (counted). Chunks that
// are not whole episodes of the run's task are rejected and counted.
#pragma once

#include "core/service.h"
#include "sim/task_spec.h"

namespace pse::replay {

// Runs until the context's stop flag is raised.
void RunOffPolicyReplay(ServiceContext& ctx, const sim::TaskSpec& task);

}  // namespace pse::replay
