// The replay service: receives trajectory chunks, rejects and counts malformed
// ones, keeps the accepted ones in the on-policy FIFO and answers learners'
// SampleRequests with SampleBatches; for QMIX and MADDPG it runs
// replay/offpolicy_service.h instead. One thread; the loop never blocks on a
// single topic for long, so requests and chunks are both served promptly.
#pragma once

#include "core/service.h"

namespace pse::replay {

// Runs until the context's stop flag is raised.
void RunReplayService(ServiceContext& ctx);

}  // namespace pse::replay
