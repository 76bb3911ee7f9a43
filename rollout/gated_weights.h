// The weights a one-shot tool (pse status, pse pull-weights) or a robot's policy node trusts: every
// snapshot heard on a run's weights topic goes through the gate the actors
// use (rollout/weights_gate.h), so a stranger's copy with a huge version or
// an epoch from the future is refused here too, and what was refused is
// counted by reason for the tool to show.
//
//   GatedWeightsReader reader(participant, config);
//   while (!reader.newest() && Clock::now() < deadline) reader.Listen(100ms);
//   if (!reader.refused().empty()) puts(reader.RefusalSummary().c_str());
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "core/bus/participant.h"
#include "core/bus/subscriber.h"
#include "proto/config.pb.h"
#include "proto/weights.pb.h"
#include "rollout/weights_gate.h"

namespace pse::rollout {

class GatedWeightsReader {
 public:
  GatedWeightsReader(bus::Participant& participant, const proto::ExperimentConfig& config);

  // Waits up to `timeout` for snapshots and passes each through the gate.
  void Listen(std::chrono::milliseconds timeout);

  // The newest snapshot the gate adopted, if any.
  const std::optional<proto::WeightsSnapshot>& newest() const { return newest_; }
  // Snapshots refused, by reason (weights_refusal).
  const std::map<std::string, int>& refused() const { return refused_; }
  // "refused 20 snapshots (future_epoch 20): <the first one's detail>", or "".
  std::string RefusalSummary() const;

  // Called for every refusal with its reason and detail (a service counts them).
  std::function<void(const std::string& reason, const std::string& detail)> on_refused;

 private:
  bus::Subscriber<proto::WeightsSnapshot> weights_;
  WeightsGate gate_;
  std::optional<proto::WeightsSnapshot> newest_;
  std::map<std::string, int> refused_;
  std::string first_detail_;
};

}  // namespace pse::rollout
