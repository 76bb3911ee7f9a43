#include "core/sealed_files.h"

#include <google/protobuf/descriptor.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/error.h"
#include "core/file_io.h"
#include "core/sha256.h"

namespace pse {
namespace fs = std::filesystem;
namespace {

constexpr char kDigestLength = 0x20;
constexpr size_t kSealBytes = 2 + 32;

std::string HexToBytes(const std::string& hex) {
  std::string bytes(hex.size() / 2, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(std::stoi(hex.substr(2 * i, 2), nullptr, 16));
  return bytes;
}

// The digest field of `m`'s type; throws unless it is a `bytes` field whose
// tag fits one byte (numbers 1–15).
const google::protobuf::FieldDescriptor& DigestField(const google::protobuf::Message& m, int number) {
  const google::protobuf::FieldDescriptor* f = m.GetDescriptor()->FindFieldByNumber(number);
  if (f == nullptr || f->type() != google::protobuf::FieldDescriptor::TYPE_BYTES || f->is_repeated() || number < 1 ||
      number > 15) {
    throw Error("sealed message: " + m.GetTypeName() + " has no single bytes field " + std::to_string(number) +
                " (1–15) for its digest");
  }
  return *f;
}

char DigestTag(int number) { return static_cast<char>((number << 3) | 2); }  // Length-delimited.

bool HasPrefix(const std::string& name, const std::string& prefix) { return name.rfind(prefix, 0) == 0; }

}  // namespace

std::string SealMessage(const google::protobuf::Message& m, int digest_field) {
  const google::protobuf::FieldDescriptor& field = DigestField(m, digest_field);
  std::string bytes;
  if (m.GetReflection()->HasField(m, &field)) {
    std::unique_ptr<google::protobuf::Message> unsealed(m.New());
    unsealed->CopyFrom(m);
    unsealed->GetReflection()->ClearField(unsealed.get(), &field);
    bytes = unsealed->SerializeAsString();
  } else {
    bytes = m.SerializeAsString();
  }
  const std::string digest = HexToBytes(Sha256Hex(bytes));
  bytes.push_back(DigestTag(digest_field));
  bytes.push_back(kDigestLength);
  bytes += digest;
  return bytes;
}

std::string OpenSealedMessage(const std::string& bytes, int digest_field, google::protobuf::Message* out) {
  const google::protobuf::FieldDescriptor& field = DigestField(*out, digest_field);
  // Every sealed file holds at least its digest; an empty one is a write that
  // never reached the disk (a power loss after the rename), not a legacy file.
  if (bytes.empty()) return "is empty (a write cut short, e.g. by a power loss)";
  if (!out->ParseFromString(bytes)) return "does not parse (corrupt or not a " + out->GetTypeName() + ")";
  const google::protobuf::Reflection& reflection = *out->GetReflection();
  if (!reflection.HasField(*out, &field)) return "";  // Legacy: no digest to check.
  const bool sealed_at_end = bytes.size() >= kSealBytes && bytes[bytes.size() - kSealBytes] == DigestTag(digest_field) &&
                             bytes[bytes.size() - kSealBytes + 1] == kDigestLength;
  const std::string digest = reflection.GetString(*out, &field);
  if (!sealed_at_end || digest.size() != 32) return "digest mismatch (the digest is not the last field)";
  if (HexToBytes(Sha256Hex(std::string_view(bytes).substr(0, bytes.size() - kSealBytes))) != digest) {
    return "digest mismatch (damaged or cut short)";
  }
  return "";
}

std::string SealedFilePath(const std::string& dir, const std::string& prefix, uint64_t seq) {
  char name[32];
  std::snprintf(name, sizeof(name), "%08llu.pb", static_cast<unsigned long long>(seq));
  return (fs::path(dir) / (prefix + name)).string();
}

std::string WriteSealedFile(const std::string& dir, const std::string& prefix, uint64_t seq, const std::string& bytes,
                            const AtomicWrite& write) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create " + dir + ": " + ec.message());
  const std::string path = SealedFilePath(dir, prefix, seq);
  if (write) {
    write(path, bytes);
  } else {
    WriteFileAtomically(path, bytes);
  }
  return path;
}

std::vector<std::string> SealedFiles(const std::string& dir, const std::string& prefix) {
  std::vector<std::string> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (HasPrefix(entry.path().filename().string(), prefix) && entry.path().extension() == ".pb") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.rbegin(), files.rend());  // Zero-padded sequence numbers: newest first.
  return files;
}

std::string NewestSealedFile(const std::string& dir, const std::string& prefix) {
  const std::vector<std::string> files = SealedFiles(dir, prefix);
  return files.empty() ? "" : files.front();
}

void PruneSealedFiles(const std::string& dir, const std::string& prefix, uint32_t keep) {
  const std::vector<std::string> files = SealedFiles(dir, prefix);
  std::error_code ec;
  for (size_t i = keep; i < files.size(); ++i) fs::remove(files[i], ec);
}

std::string NewestReadableSealedFile(const std::string& dir, const std::string& prefix, const std::string& what,
                                     const std::function<std::string(const std::string& path)>& read,
                                     std::vector<std::string>* skipped) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return "";
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (HasPrefix(name, prefix) && name.size() > 7 && name.compare(name.size() - 7, 7, ".pb.tmp") == 0) {
      spdlog::warn("{}: skipped {}: a write that did not finish (removed)", what, entry.path().string());
      if (skipped != nullptr) skipped->push_back(entry.path().string());
      fs::remove(entry.path(), ec);
    }
  }
  for (const std::string& path : SealedFiles(dir, prefix)) {
    const std::string problem = read(path);
    if (problem.empty()) return path;
    fs::rename(path, path + ".unreadable", ec);
    spdlog::warn("{}: skipped {}: {}; renamed to {}.unreadable; trying the one before", what, path, problem, path);
    if (skipped != nullptr) skipped->push_back(path);
  }
  return "";
}

}  // namespace pse
