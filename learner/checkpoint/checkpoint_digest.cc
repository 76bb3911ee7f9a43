#include "learner/checkpoint/checkpoint_digest.h"

#include "core/sealed_files.h"

namespace pse::learner {
namespace {

constexpr int kDigestField = proto::Checkpoint::kPayloadSha256FieldNumber;

}  // namespace

std::string SealCheckpoint(const proto::Checkpoint& checkpoint) { return SealMessage(checkpoint, kDigestField); }

std::string OpenCheckpoint(const std::string& bytes, proto::Checkpoint* out) {
  return OpenSealedMessage(bytes, kDigestField, out);
}

}  // namespace pse::learner
