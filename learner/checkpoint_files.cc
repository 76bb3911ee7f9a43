#include "learner/checkpoint_files.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file_io.h"

namespace pse::learner {
namespace fs = std::filesystem;

std::string WriteCheckpoint(const std::string& dir, uint64_t iteration, const proto::Checkpoint& checkpoint) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("checkpoint: cannot create " + dir + ": " + ec.message());
  char name[64];
  std::snprintf(name, sizeof(name), "ckpt-%08llu.pb", static_cast<unsigned long long>(iteration));
  const std::string path = (fs::path(dir) / name).string();
  try {
    WriteFileAtomically(path, checkpoint.SerializeAsString());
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

proto::Checkpoint ReadCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("checkpoint: cannot open " + path);
  proto::Checkpoint c;
  if (!c.ParseFromIstream(&in)) throw Error("checkpoint: " + path + " does not parse (corrupt or not a checkpoint)");
  return c;
}

}  // namespace pse::learner
