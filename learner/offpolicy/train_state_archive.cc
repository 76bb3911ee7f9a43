#include "learner/offpolicy/train_state_archive.h"

#include <sstream>

#include "core/error.h"

namespace pse::learner {

std::string SaveTrainState(const std::vector<ArchivePart>& parts) {
  torch::serialize::OutputArchive archive;
  for (const ArchivePart& p : parts) {
    torch::serialize::OutputArchive part;
    if (p.module != nullptr) p.module->save(part);
    if (p.optimizer != nullptr) p.optimizer->save(part);
    archive.write(p.name, part);
  }
  std::ostringstream bytes;
  archive.save_to(bytes);
  return bytes.str();
}

void LoadTrainState(const std::string& bytes, const std::vector<ArchivePart>& parts, const std::string& what) {
  try {
    std::istringstream in(bytes);
    torch::serialize::InputArchive archive;
    archive.load_from(in);
    for (const ArchivePart& p : parts) {
      torch::serialize::InputArchive part;
      archive.read(p.name, part);
      if (p.module != nullptr) p.module->load(part);
      if (p.optimizer != nullptr) p.optimizer->load(part);
    }
  } catch (const c10::Error& e) {
    throw Error("checkpoint: " + what + " do not load: " + e.what_without_backtrace());
  }
}

}  // namespace pse::learner
