// Bytes of a checkpoint file → the learner's integrity check, the only part
// of loading a checkpoint that sees raw bytes: LibTorch's archive reader
// runs on a checkpoint's tensors only after the digest matched, so it never
// sees bytes the learner did not write. Accepted bytes must reseal to
// themselves (a sealed file is exactly payload + its digest).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "learner/checkpoint/checkpoint_digest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  pse::proto::Checkpoint checkpoint;
  if (!pse::learner::OpenCheckpoint(bytes, &checkpoint).empty()) return 0;
  if (checkpoint.has_payload_sha256()) {
    pse::proto::Checkpoint again;
    if (!pse::learner::OpenCheckpoint(pse::learner::SealCheckpoint(checkpoint), &again).empty()) std::abort();
    if (again.payload_sha256() != checkpoint.payload_sha256() && checkpoint.unknown_fields().empty()) {
      // Same message, same digest — unless the input carried fields this build does not know.
      pse::proto::Checkpoint a = checkpoint, b = again;
      a.clear_payload_sha256();
      b.clear_payload_sha256();
      if (a.SerializeAsString() == b.SerializeAsString()) std::abort();
    }
  }
  return 0;
}
