#include "learner/checkpoint/checkpoint_digest.h"

#include "core/sha256.h"

namespace pse::learner {
namespace {

constexpr char kDigestTag = 0x7a;  // Field 15, length-delimited.
constexpr char kDigestLength = 0x20;
constexpr size_t kSealBytes = 2 + 32;

std::string HexToBytes(const std::string& hex) {
  std::string bytes(hex.size() / 2, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(std::stoi(hex.substr(2 * i, 2), nullptr, 16));
  return bytes;
}

}  // namespace

std::string SealCheckpoint(const proto::Checkpoint& checkpoint) {
  proto::Checkpoint unsealed = checkpoint;
  unsealed.clear_payload_sha256();
  std::string bytes = unsealed.SerializeAsString();
  const std::string digest = HexToBytes(Sha256Hex(bytes));
  bytes.push_back(kDigestTag);
  bytes.push_back(kDigestLength);
  bytes += digest;
  return bytes;
}

std::string OpenCheckpoint(const std::string& bytes, proto::Checkpoint* out) {
  if (!out->ParseFromString(bytes)) return "does not parse (corrupt or not a checkpoint)";
  if (!out->has_payload_sha256()) return "";  // Legacy: no digest to check.
  const bool sealed_at_end = bytes.size() >= kSealBytes && bytes[bytes.size() - kSealBytes] == kDigestTag &&
                             bytes[bytes.size() - kSealBytes + 1] == kDigestLength;
  if (!sealed_at_end || out->payload_sha256().size() != 32) return "digest mismatch (the digest is not the last field)";
  const std::string payload = bytes.substr(0, bytes.size() - kSealBytes);
  if (HexToBytes(Sha256Hex(payload)) != out->payload_sha256()) return "digest mismatch (damaged or cut short)";
  return "";
}

}  // namespace pse::learner
