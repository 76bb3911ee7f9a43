// Saved state that a crash cannot half-write and damage cannot slip past: the
// learner's checkpoints and the off-policy replay's table.
//
// A sealed message carries a SHA-256 of its own bytes in one of its `bytes`
// fields (the digest field, number 1–15), serialised last: the bytes are
// `payload || tag || 0x20 || SHA-256(payload)`, so every protobuf reader
// still parses them, and a file cut short or damaged is refused before
// anything reads what it holds. Messages without the digest (written before
// it existed) are read as they are; empty bytes are refused.
//
// Sealed files live in one folder as <prefix><seq, 8 digits>.pb, written
// atomically (temporary file + rename) and ordered by name.
#pragma once

#include <google/protobuf/message.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pse {

// The bytes of `m` (its digest field ignored) with the digest appended.
std::string SealMessage(const google::protobuf::Message& m, int digest_field);

// Parses sealed (or digest-free) bytes into *out. Returns "" or why they are
// refused: "does not parse …", "digest mismatch (…)".
std::string OpenSealedMessage(const std::string& bytes, int digest_field, google::protobuf::Message* out);

// dir/<prefix><seq>.pb.
std::string SealedFilePath(const std::string& dir, const std::string& prefix, uint64_t seq);

// Writes `bytes` to `path` atomically (WriteFileAtomically, or a test's
// slower stand-in); throws pse::Error.
using AtomicWrite = std::function<void(const std::string& path, const std::string& bytes)>;

// Creates `dir` if needed and writes `bytes` (a sealed message) atomically as
// SealedFilePath(dir, prefix, seq) with `write` (default: WriteFileAtomically);
// returns the path. Throws pse::Error.
std::string WriteSealedFile(const std::string& dir, const std::string& prefix, uint64_t seq, const std::string& bytes,
                            const AtomicWrite& write = nullptr);

// Every <prefix>*.pb in `dir`, newest first (none if `dir` is missing).
std::vector<std::string> SealedFiles(const std::string& dir, const std::string& prefix);

// The newest <prefix>*.pb in `dir`, or "" if there is none.
std::string NewestSealedFile(const std::string& dir, const std::string& prefix);

// Deletes all but the `keep` newest <prefix>*.pb in `dir`.
void PruneSealedFiles(const std::string& dir, const std::string& prefix, uint32_t keep);

// The newest <prefix>*.pb in `dir` for which `read(path)` returns "" (read
// keeps what it parsed), or "" if none does. Each newer one that does not
// is renamed to *.pb.unreadable (kept for a look, out of the way of pruning
// and resumes) and each unfinished write (*.pb.tmp) removed; both are logged
// with the reason, under `what` ("checkpoint", "replay table"), and
// appended to `skipped` if given.
std::string NewestReadableSealedFile(const std::string& dir, const std::string& prefix, const std::string& what,
                                     const std::function<std::string(const std::string& path)>& read,
                                     std::vector<std::string>* skipped = nullptr);

}  // namespace pse
