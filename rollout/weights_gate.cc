#include "rollout/weights_gate.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace pse::rollout {

int64_t UnixNowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

WeightsGateOptions WeightsGateOptionsFromConfig(const proto::ExperimentConfig& config) {
  WeightsGateOptions o;
  const proto::ServiceConfig& s = config.services();
  o.max_version_jump = s.max_version_jump();
  o.max_clock_skew_ms = std::llround(1000 * s.max_clock_skew_s());
  o.epoch_silence_ms = std::llround(1000 * s.epoch_silence_s());
  return o;
}

WeightsGate::Verdict WeightsGate::Check(const proto::WeightsSnapshot& w, std::string* reason, std::string* detail) {
  if (w.learner_iteration() > w.version()) {
    *reason = weights_refusal::kIterationAhead;
    *detail = "version " + std::to_string(w.version()) + " claims learner_iteration " +
              std::to_string(w.learner_iteration()) + " (λ's k counts updates at most)";
    return Verdict::kRefuse;
  }
  const int64_t now = options_.now_unix_ms();
  const bool same_epoch = adopted_ && w.learner_epoch() == epoch_;
  if (!same_epoch && w.epoch_started_unix_ms() > now + options_.max_clock_skew_ms) {
    *reason = weights_refusal::kFutureEpoch;
    *detail = "version " + std::to_string(w.version()) + " of learner epoch " + std::to_string(w.learner_epoch()) +
              ", which begins " + std::to_string((w.epoch_started_unix_ms() - now) / 1000) +
              " s from now (more than services.max_clock_skew_s ahead of this clock)";
    return Verdict::kRefuse;
  }
  if (!adopted_) return Verdict::kAdopt;
  if (same_epoch) {
    heard_ms_ = now;
    if (w.version() <= version_) return Verdict::kNotNewer;
  }
  if (!same_epoch && std::find(left_.begin(), left_.end(), w.learner_epoch()) != left_.end()) {
    *reason = weights_refusal::kSilentEpoch;
    *detail = "version " + std::to_string(w.version()) + " of learner epoch " + std::to_string(w.learner_epoch()) +
              ", which went silent for more than services.epoch_silence_s and was left";
    return Verdict::kRefuse;
  }
  if (!same_epoch && w.epoch_started_unix_ms() <= epoch_started_ms_ && !Silent(now)) {
    *reason = weights_refusal::kOldEpoch;
    *detail = "version " + std::to_string(w.version()) + " of learner epoch " + std::to_string(w.learner_epoch()) +
              ", which began no later than the epoch in use (" + std::to_string(epoch_) + ", heard " +
              std::to_string((now - heard_ms_) / 1000) + " s ago)";
    return Verdict::kRefuse;
  }
  if (w.version() > version_ + options_.max_version_jump) {
    *reason = weights_refusal::kVersionJump;
    *detail = "version " + std::to_string(w.version()) + " is more than " + std::to_string(options_.max_version_jump) +
              " ahead of version " + std::to_string(version_) + " in use";
    return Verdict::kRefuse;
  }
  return Verdict::kAdopt;
}

void WeightsGate::Adopt(const proto::WeightsSnapshot& w) {
  const int64_t now = options_.now_unix_ms();
  if (adopted_ && w.learner_epoch() != epoch_ && Silent(now)) {
    constexpr size_t kRemembered = 16;
    if (left_.size() == kRemembered) left_.erase(left_.begin());
    left_.push_back(epoch_);
  }
  adopted_ = true;
  version_ = w.version();
  epoch_ = w.learner_epoch();
  epoch_started_ms_ = w.epoch_started_unix_ms();
  heard_ms_ = now;
}

}  // namespace pse::rollout
