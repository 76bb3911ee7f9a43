#include "tools/learner_phases.h"

#include <algorithm>

#include "core/http_get.h"

namespace pse::tools {

std::optional<LearnerPhases> ReadLearnerPhases(const std::string& body, double at_s, int incarnation) {
  const auto wait = PrometheusValue(body, "pse_learner_seconds_total{phase=\"wait\"}");
  const auto prepare = PrometheusValue(body, "pse_learner_seconds_total{phase=\"prepare\"}");
  const auto update = PrometheusValue(body, "pse_learner_seconds_total{phase=\"update\"}");
  if (!wait || !prepare || !update) return std::nullopt;
  return LearnerPhases{at_s, incarnation, *wait, *prepare, *update};
}

std::optional<PhaseShares> SharesBetween(const LearnerPhases& from, const LearnerPhases& to) {
  const double wait = to.wait - from.wait, prepare = to.prepare - from.prepare, update = to.update - from.update;
  const double apart = to.at_s - from.at_s;
  if (from.incarnation != to.incarnation || apart <= 0 || wait < 0 || prepare < 0 || update < 0) return std::nullopt;
  const double whole = std::max(apart, wait + prepare + update);
  return PhaseShares{wait / whole, update / whole};
}

}  // namespace pse::tools
