// The learners' weights version an on-policy replay judges staleness by: the
// newest version among the learners heard from lately. A learner that died
// and came back from an older checkpoint asks under a new id (the id carries
// its process id); the dead one's last version stops counting once it has
// been silent `silence` longer than the newest request, so it cannot hold the
// lag window above what the fleet now trains (every chunk would be dropped
// stale, and the new learner would never get a batch). Not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace pse::replay {

class LearnerVersions {
 public:
  using Clock = std::chrono::steady_clock;
  explicit LearnerVersions(Clock::duration silence) : silence_(silence) {}

  // A request from `learner_id` at `version`, at `now` (the server's clock, never going back).
  void Heard(const std::string& learner_id, uint64_t version, Clock::time_point now);

  // The newest version among the learners still counted; nullopt before any request.
  std::optional<uint64_t> current() const { return current_; }

 private:
  struct LastRequest {
    uint64_t version = 0;
    Clock::time_point at;
  };
  Clock::duration silence_;
  std::map<std::string, LastRequest> learners_;
  std::optional<uint64_t> current_;
};

}  // namespace pse::replay
