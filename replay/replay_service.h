// The replay service: the on-policy server (onpolicy_server.h) or, for QMIX
// and MADDPG, the off-policy one (offpolicy_server.h), fed by the bus's
// trajectory, request and credit topics, with their stats as Prometheus
// series (replay_metrics.h). One thread; the loop never blocks on a single
// topic for long, so requests and chunks are both served promptly. The
// off-policy table is saved to, and on start restored from, `table_dir`
// (replay/table_checkpoint.h; "" saves nothing).
#pragma once

#include <string>

#include "core/service.h"

namespace pse::replay {

// Runs until the context's stop flag is raised.
void RunReplayService(ServiceContext& ctx, const std::string& table_dir);

}  // namespace pse::replay
