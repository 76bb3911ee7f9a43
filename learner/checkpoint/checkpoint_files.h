// Checkpoint files in a folder: ckpt-<iteration>.pb, written atomically
// (temporary file + rename), the newest found by name. Throws pse::Error for
// unwritable folders and files that do not parse.
//
// Test hook: with PSE_TEST_CHECKPOINT_PAUSE_MS=N in the environment, a write
// stops for N ms after half the bytes (logging "checkpoint: paused mid-write
// of …"), so that a test can kill the process while it writes; with
// PSE_TEST_CHECKPOINT_PAUSE_FROM=I, only writes of iteration ≥ I do.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "proto/checkpoint.pb.h"

namespace pse::learner {

// Writes `checkpoint` as dir/ckpt-<iteration>.pb; returns the path.
std::string WriteCheckpoint(const std::string& dir, uint64_t iteration, const proto::Checkpoint& checkpoint);

// Deletes all but the `keep` newest checkpoint files in `dir`.
void PruneCheckpoints(const std::string& dir, uint32_t keep);

// The newest checkpoint file in `dir`, or "" if there is none.
std::string NewestCheckpoint(const std::string& dir);

// The newest checkpoint in `dir` that reads back, or "" if none does. Each
// newer one that does not (corrupt, damaged: see checkpoint_digest.h) is
// renamed to *.pb.unreadable, each unfinished write left behind
// (ckpt-*.pb.tmp) removed; both are logged by name with the reason and
// appended to `skipped` if given. The checkpoint it read goes to `read` if given.
std::string NewestReadableCheckpoint(const std::string& dir, std::vector<std::string>* skipped = nullptr,
                                     proto::Checkpoint* read = nullptr);

// The newest checkpoint in `dir` that reads back, or "" if none does. Unlike
// NewestReadableCheckpoint it touches nothing, so a supervisor may ask while
// a learner writes the next one.
std::string FindReadableCheckpoint(const std::string& dir);

proto::Checkpoint ReadCheckpoint(const std::string& path);

}  // namespace pse::learner
