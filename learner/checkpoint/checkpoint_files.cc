#include "learner/checkpoint/checkpoint_files.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <utility>

#include "core/error.h"
#include "core/file_io.h"
#include "learner/checkpoint/checkpoint_digest.h"

namespace pse::learner {
namespace fs = std::filesystem;
namespace {

// WriteFileAtomically with the test hook's pause after half the bytes.
void WriteWithPause(const std::string& path, const std::string& bytes, int pause_ms) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    const std::streamsize half = static_cast<std::streamsize>(bytes.size() / 2);
    out.write(bytes.data(), half);
    out.flush();
    spdlog::warn("checkpoint: paused mid-write of {} for {} ms (PSE_TEST_CHECKPOINT_PAUSE_MS)", path, pause_ms);
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
    out.write(bytes.data() + half, static_cast<std::streamsize>(bytes.size()) - half);
    if (!out.flush()) throw Error("cannot write " + tmp);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw Error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

}  // namespace

std::string WriteCheckpoint(const std::string& dir, uint64_t iteration, const proto::Checkpoint& checkpoint) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("checkpoint: cannot create " + dir + ": " + ec.message());
  char name[64];
  std::snprintf(name, sizeof(name), "ckpt-%08llu.pb", static_cast<unsigned long long>(iteration));
  const std::string path = (fs::path(dir) / name).string();
  const char* pause = std::getenv("PSE_TEST_CHECKPOINT_PAUSE_MS");
  const char* from = std::getenv("PSE_TEST_CHECKPOINT_PAUSE_FROM");
  if (from != nullptr && iteration < std::strtoull(from, nullptr, 10)) pause = nullptr;
  try {
    if (pause == nullptr) {
      WriteFileAtomically(path, SealCheckpoint(checkpoint));
    } else {
      WriteWithPause(path, SealCheckpoint(checkpoint), std::atoi(pause));
    }
  } catch (const Error& e) {
    throw Error(std::string("checkpoint: ") + e.what());
  }
  return path;
}

std::string NewestCheckpoint(const std::string& dir) {
  std::string newest;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return newest;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("ckpt-", 0) == 0 && entry.path().extension() == ".pb" &&
        (newest.empty() || name > fs::path(newest).filename().string())) {
      newest = entry.path().string();
    }
  }
  return newest;
}

void PruneCheckpoints(const std::string& dir, uint32_t keep) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("ckpt-", 0) == 0 && entry.path().extension() == ".pb") files.push_back(entry.path());
  }
  if (files.size() <= keep) return;
  std::sort(files.begin(), files.end());  // Zero-padded iterations: oldest first.
  for (size_t i = 0; i + keep < files.size(); ++i) fs::remove(files[i], ec);
}

std::string NewestReadableCheckpoint(const std::string& dir, std::vector<std::string>* skipped,
                                     proto::Checkpoint* read) {
  std::vector<std::string> candidates;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return "";
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("ckpt-", 0) != 0) continue;
    if (entry.path().extension() == ".pb") {
      candidates.push_back(entry.path().string());
    } else if (name.size() > 7 && name.compare(name.size() - 7, 7, ".pb.tmp") == 0) {
      spdlog::warn("checkpoint: skipped {}: a write that did not finish (removed)", entry.path().string());
      if (skipped != nullptr) skipped->push_back(entry.path().string());
      fs::remove(entry.path(), ec);
    }
  }
  std::sort(candidates.rbegin(), candidates.rend());  // Zero-padded iterations: newest first.
  for (const std::string& path : candidates) {
    try {
      proto::Checkpoint c = ReadCheckpoint(path);
      if (read != nullptr) *read = std::move(c);
      return path;
    } catch (const Error& e) {
      // Set aside, not deleted (for a look), and out of the way of pruning and resumes.
      fs::rename(path, path + ".unreadable", ec);
      spdlog::warn("checkpoint: skipped {}: {}; renamed to {}.unreadable; trying the one before", path, e.what(), path);
      if (skipped != nullptr) skipped->push_back(path);
    }
  }
  return "";
}

proto::Checkpoint ReadCheckpoint(const std::string& path) {
  const std::optional<std::string> bytes = ReadWholeFile(path);
  if (!bytes) throw Error("checkpoint: cannot open " + path);
  proto::Checkpoint c;
  const std::string problem = OpenCheckpoint(*bytes, &c);
  if (!problem.empty()) throw Error("checkpoint: " + path + " " + problem);
  return c;
}

}  // namespace pse::learner
