// Which published weights an actor (or the quantifier, whose λ follows the
// learner's version) adopts. Weights carry the epoch of the
// learner process that made them (random, new on every learner start) and
// when that epoch began. An actor follows one epoch: within it only newer
// versions, and none more than `max_version_jump` ahead of the one in use
// (a stranger's copy of a snapshot with a huge version would otherwise hold
// the actor forever: nothing real is ever "newer"); another epoch only if it
// began later (a restarted learner resumes at its checkpoint's version,
// which may be below the one in use). The first snapshot is taken as it is.
// Not thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "proto/weights.pb.h"

namespace pse::rollout {

namespace weights_refusal {
inline constexpr char kOldEpoch[] = "old_epoch";        // Another learner epoch that began no later.
inline constexpr char kVersionJump[] = "version_jump";  // Too far ahead of the version in use.
}  // namespace weights_refusal

// Where a loop's weights come from (the bus in a service, a fake in tests).
class WeightsSource {
 public:
  virtual ~WeightsSource() = default;
  // The newest snapshot that arrived since the last call, if any; never blocks.
  virtual std::optional<proto::WeightsSnapshot> Poll() = 0;
};

class WeightsGate {
 public:
  explicit WeightsGate(uint64_t max_version_jump) : max_jump_(max_version_jump) {}

  enum class Verdict { kAdopt, kNotNewer, kRefuse };
  // kRefuse sets *reason (a weights_refusal value) and *detail.
  Verdict Check(const proto::WeightsSnapshot& w, std::string* reason, std::string* detail) const;
  // Follows `w` from now on (call after it loaded).
  void Adopt(const proto::WeightsSnapshot& w);
  // The learner epoch followed (0 before the first snapshot).
  uint64_t epoch() const { return epoch_; }

 private:
  uint64_t max_jump_;
  bool adopted_ = false;
  uint64_t version_ = 0, epoch_ = 0;
  int64_t epoch_started_ms_ = 0;
};

}  // namespace pse::rollout
