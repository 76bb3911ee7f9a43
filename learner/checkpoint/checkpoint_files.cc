#include "learner/checkpoint/checkpoint_files.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdlib>
#include <thread>
#include <utility>

#include "core/error.h"
#include "core/file_io.h"
#include "core/sealed_files.h"
#include "learner/checkpoint/checkpoint_digest.h"

namespace pse::learner {
namespace {

constexpr char kPrefix[] = "ckpt-";

}  // namespace

std::string WriteCheckpoint(const std::string& dir, uint64_t iteration, const proto::Checkpoint& checkpoint) {
  const char* pause = std::getenv("PSE_TEST_CHECKPOINT_PAUSE_MS");
  const char* from = std::getenv("PSE_TEST_CHECKPOINT_PAUSE_FROM");
  if (from != nullptr && iteration < std::strtoull(from, nullptr, 10)) pause = nullptr;
  AtomicWrite write;
  if (pause != nullptr) {
    write = [ms = std::atoi(pause)](const std::string& path, const std::string& bytes) {
      WriteFileAtomically(path, bytes, Durability::kDisk, [&] {
        spdlog::warn("checkpoint: paused mid-write of {} for {} ms (PSE_TEST_CHECKPOINT_PAUSE_MS)", path, ms);
        std::this_thread::sleep_for(std::chrono::milliseconds(ms));
      });
    };
  }
  try {
    return WriteSealedFile(dir, kPrefix, iteration, SealCheckpoint(checkpoint), write);
  } catch (const Error& e) {
    throw Error(std::string("checkpoint: ") + e.what());
  }
}

std::string NewestCheckpoint(const std::string& dir) { return NewestSealedFile(dir, kPrefix); }

void PruneCheckpoints(const std::string& dir, uint32_t keep) { PruneSealedFiles(dir, kPrefix, keep); }

std::string NewestReadableCheckpoint(const std::string& dir, std::vector<std::string>* skipped,
                                     proto::Checkpoint* read) {
  return NewestReadableSealedFile(
      dir, kPrefix, "checkpoint",
      [&](const std::string& path) -> std::string {
        try {
          proto::Checkpoint c = ReadCheckpoint(path);
          if (read != nullptr) *read = std::move(c);
          return "";
        } catch (const Error& e) {
          return e.what();
        }
      },
      skipped);
}

std::string FindReadableCheckpoint(const std::string& dir) {
  for (const std::string& path : SealedFiles(dir, kPrefix)) {
    try {
      ReadCheckpoint(path);
      return path;
    } catch (const Error&) {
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
