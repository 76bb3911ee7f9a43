#include "replay/learner_versions.h"

#include <algorithm>

namespace pse::replay {

void LearnerVersions::Heard(const std::string& learner_id, uint64_t version, Clock::time_point now) {
  learners_[learner_id] = LastRequest{version, now};  // A learner's own versions only go up.
  uint64_t newest = version;
  for (auto it = learners_.begin(); it != learners_.end();) {
    if (now - it->second.at > silence_) {
      it = learners_.erase(it);
      continue;
    }
    newest = std::max(newest, it->second.version);
    ++it;
  }
  current_ = newest;
}

}  // namespace pse::replay
