// Where a learner's time went between two of pse up's status rows: the shares
// of the time it spent waiting for a batch and updating, from its
// pse_learner_seconds_total{phase="wait"|"prepare"|"update"} counters.
#pragma once

#include <optional>
#include <string>

namespace pse::tools {

// One reading of the counters, with when it was taken and which process of
// the learner it came from (pse up's restart count: a restarted learner's
// counters begin at 0 again).
struct LearnerPhases {
  double at_s = 0;  // Seconds since the run began.
  int incarnation = 0;
  double wait = 0, prepare = 0, update = 0;
};

struct PhaseShares {
  double wait = 0, update = 0;  // Each in [0, 1], their sum at most 1.
};

// The counters in a /metrics body; nullopt if the scrape failed or any is
// missing.
std::optional<LearnerPhases> ReadLearnerPhases(const std::string& metrics_body, double at_s, int incarnation);

// The shares between two readings of one learner process; nullopt if they
// are of two processes, not in order, or a counter went back. A phase is
// counted when it ends, so one that began before `from` may add more seconds
// than the readings are apart: the shares are then of the counted time.
std::optional<PhaseShares> SharesBetween(const LearnerPhases& from, const LearnerPhases& to);

}  // namespace pse::tools
