// Checkpoint files in a folder: ckpt-<iteration>.pb, written atomically
// (temporary file + rename), the newest found by name. Throws pse::Error for
// unwritable folders and files that do not parse.
#pragma once

#include <cstdint>
#include <string>

#include "proto/checkpoint.pb.h"

namespace pse::learner {

// Writes `checkpoint` as dir/ckpt-<iteration>.pb; returns the path.
std::string WriteCheckpoint(const std::string& dir, uint64_t iteration, const proto::Checkpoint& checkpoint);

// The newest checkpoint file in `dir`, or "" if there is none.
std::string NewestCheckpoint(const std::string& dir);

proto::Checkpoint ReadCheckpoint(const std::string& path);

}  // namespace pse::learner
