// Range checks of an ExperimentConfig, declared as one table of rules.
// Internal to core/config: config.cc calls it after parsing.
#pragma once

#include <google/protobuf/text_format.h>

#include <string>

#include "proto/config.pb.h"

namespace pse::config {

// Throws ConfigError for the first rule that a field set in the file breaks.
// `tree` holds where each field was written, for the line number.
void ValidateConfig(const proto::ExperimentConfig& config,
                    const google::protobuf::TextFormat::ParseInfoTree& tree,
                    const std::string& filename);

// True when every rule names an existing numeric field (checked by a test).
bool AllRulePathsExist();

}  // namespace pse::config
