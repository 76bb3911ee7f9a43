// Reading a policy's weights from disk: a snapshot `pse pull-weights` wrote,
// or the one inside a trainer's or learner's checkpoint.
#pragma once

#include <string>

#include "proto/weights.pb.h"
#include "sim/env.h"

namespace pse::tools {

// Throws pse::Error naming the file if it cannot be read or is neither.
proto::WeightsSnapshot ReadWeightsFile(const std::string& path);

// The world options a policy's own spec fixes, whatever the config says:
// formation change's discrete wheels (QMIX) and wildlife's grid (its image).
void FitEnvToPolicy(proto::Task task, const proto::ModelSpec& spec, sim::EnvOptions* env);

}  // namespace pse::tools
