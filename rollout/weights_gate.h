// Which published weights an actor (or the quantifier, whose λ follows the
// learner's version) adopts. Weights carry the epoch of the
// learner process that made them (random, new on every learner start) and
// when that epoch began. An actor follows one epoch: within it only newer
// versions, and none more than `max_version_jump` ahead of the one in use
// (a stranger's copy of a snapshot with a huge version would otherwise hold
// the actor forever: nothing real is ever "newer"); another epoch only if it
// began later (a restarted learner resumes at its checkpoint's version,
// which may be below the one in use) but not beyond `max_clock_skew_ms`
// in the future, or if the epoch followed has gone silent for
// `epoch_silence_ms` (a forged epoch that captured the actor yields to the
// learner that is still publishing, and is not followed again). The first
// snapshot is taken unless its epoch begins in the future. A snapshot whose
// learner_iteration (λ's k) is past its version is refused: a learner's k
// counts updates at most, and a forged k would switch the published λ off.
// Without DDS Security these are sanity checks against strays and simple
// forgeries, not security. Not thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "proto/config.pb.h"
#include "proto/weights.pb.h"

namespace pse::rollout {

namespace weights_refusal {
inline constexpr char kOldEpoch[] = "old_epoch";        // Another learner epoch that began no later.
inline constexpr char kVersionJump[] = "version_jump";  // Too far ahead of the version in use.
inline constexpr char kFutureEpoch[] = "future_epoch";  // An epoch that begins beyond the clock-skew bound.
inline constexpr char kSilentEpoch[] = "silent_epoch";  // An epoch left after it went silent.
inline constexpr char kIterationAhead[] = "iteration_ahead";  // learner_iteration past the version.
}  // namespace weights_refusal

// Milliseconds since the Unix epoch, the wall clock snapshots are stamped with.
int64_t UnixNowMs();

// Config: services.max_version_jump, max_clock_skew_s, epoch_silence_s.
struct WeightsGateOptions {
  uint64_t max_version_jump = 100000;
  int64_t max_clock_skew_ms = 60000;
  int64_t epoch_silence_ms = 30000;  // 0: the epoch followed never yields to an earlier one.
  std::function<int64_t()> now_unix_ms = UnixNowMs;  // Tests move it by hand.
};
WeightsGateOptions WeightsGateOptionsFromConfig(const proto::ExperimentConfig& config);

// Where a loop's weights come from (the bus in a service, a fake in tests).
class WeightsSource {
 public:
  virtual ~WeightsSource() = default;
  // The newest snapshot that arrived since the last call, if any; never blocks.
  virtual std::optional<proto::WeightsSnapshot> Poll() = 0;
};

class WeightsGate {
 public:
  explicit WeightsGate(WeightsGateOptions options) : options_(std::move(options)) {}

  enum class Verdict { kAdopt, kNotNewer, kRefuse };
  // kRefuse sets *reason (a weights_refusal value) and *detail. A snapshot of
  // the epoch followed, newer or not, counts as hearing from it.
  Verdict Check(const proto::WeightsSnapshot& w, std::string* reason, std::string* detail);
  // Follows `w` from now on (call after it loaded).
  void Adopt(const proto::WeightsSnapshot& w);
  // The learner epoch followed (0 before the first snapshot).
  uint64_t epoch() const { return epoch_; }

 private:
  WeightsGateOptions options_;
  bool adopted_ = false;
  uint64_t version_ = 0, epoch_ = 0;
  int64_t epoch_started_ms_ = 0;
  int64_t heard_ms_ = 0;  // When a snapshot of the epoch followed last arrived.
  std::vector<uint64_t> left_;  // Epochs left after they went silent (the newest few).

  bool Silent(int64_t now) const { return options_.epoch_silence_ms > 0 && now - heard_ms_ > options_.epoch_silence_ms; }
};

}  // namespace pse::rollout
