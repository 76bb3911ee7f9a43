// Checkpoint files carry a SHA-256 of their own bytes, so that a file cut
// short or damaged on disk is refused before LibTorch's archive reader (which
// is not hardened against arbitrary bytes) sees any of it.
//
// The digest is Checkpoint.payload_sha256 (field 15), the last field
// serialised: a file is `payload || 0x7a 0x20 || SHA-256(payload)`, and
// every protobuf reader still parses it. Files without one (written before
// the digest existed) are read as they are.
#pragma once

#include <string>

#include "proto/checkpoint.pb.h"

namespace pse::learner {

// The bytes of `checkpoint` (its digest field ignored) with the digest appended.
std::string SealCheckpoint(const proto::Checkpoint& checkpoint);

// Parses sealed (or legacy, digest-free) bytes into *out. Returns "" or why
// the bytes are refused: "digest mismatch (…)", "does not parse".
std::string OpenCheckpoint(const std::string& bytes, proto::Checkpoint* out);

}  // namespace pse::learner
