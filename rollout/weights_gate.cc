#include "rollout/weights_gate.h"

namespace pse::rollout {

WeightsGate::Verdict WeightsGate::Check(const proto::WeightsSnapshot& w, std::string* reason, std::string* detail) const {
  if (!adopted_) return Verdict::kAdopt;
  const bool same_epoch = w.learner_epoch() == epoch_;
  if (same_epoch && w.version() <= version_) return Verdict::kNotNewer;
  if (!same_epoch && w.epoch_started_unix_ms() <= epoch_started_ms_) {
    *reason = weights_refusal::kOldEpoch;
    *detail = "version " + std::to_string(w.version()) + " of learner epoch " + std::to_string(w.learner_epoch()) +
              ", which began no later than the epoch in use (" + std::to_string(epoch_) + ")";
    return Verdict::kRefuse;
  }
  if (w.version() > version_ + max_jump_) {
    *reason = weights_refusal::kVersionJump;
    *detail = "version " + std::to_string(w.version()) + " is more than " + std::to_string(max_jump_) +
              " ahead of version " + std::to_string(version_) + " in use";
    return Verdict::kRefuse;
  }
  return Verdict::kAdopt;
}

void WeightsGate::Adopt(const proto::WeightsSnapshot& w) {
  adopted_ = true;
  version_ = w.version();
  epoch_ = w.learner_epoch();
  epoch_started_ms_ = w.epoch_started_unix_ms();
}

}  // namespace pse::rollout
