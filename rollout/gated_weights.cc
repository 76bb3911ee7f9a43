#include "rollout/gated_weights.h"

#include <utility>

#include "core/bus/topics.h"

namespace pse::rollout {

GatedWeightsReader::GatedWeightsReader(bus::Participant& participant, const proto::ExperimentConfig& config)
    : weights_(participant, bus::topics::kWeights), gate_(WeightsGateOptionsFromConfig(config)) {}

void GatedWeightsReader::Listen(std::chrono::milliseconds timeout) {
  for (proto::WeightsSnapshot& w : weights_.Take(timeout)) {
    std::string reason, detail;
    switch (gate_.Check(w, &reason, &detail)) {
      case WeightsGate::Verdict::kAdopt:
        gate_.Adopt(w);
        newest_ = std::move(w);
        break;
      case WeightsGate::Verdict::kNotNewer:
        break;
      case WeightsGate::Verdict::kRefuse:
        if (refused_.empty()) first_detail_ = detail;
        ++refused_[reason];
        if (on_refused) on_refused(reason, detail);
        break;
    }
  }
}

std::string GatedWeightsReader::RefusalSummary() const {
  if (refused_.empty()) return "";
  int total = 0;
  std::string reasons;
  for (const auto& [reason, count] : refused_) {
    total += count;
    reasons += (reasons.empty() ? "" : ", ") + reason + " " + std::to_string(count);
  }
  return "refused " + std::to_string(total) + (total == 1 ? " snapshot (" : " snapshots (") + reasons +
         "): " + first_detail_;
}

}  // namespace pse::rollout
