// Reading a policy's weights from disk: a snapshot `pse pull-weights` wrote,
// or the one inside a trainer's or learner's checkpoint.
#pragma once

#include <string>

#include "proto/weights.pb.h"

namespace pse::tools {

// Throws pse::Error naming the file if it cannot be read or is neither.
proto::WeightsSnapshot ReadWeightsFile(const std::string& path);

}  // namespace pse::tools
