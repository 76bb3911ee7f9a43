// Validation of learners' sample requests arriving at the replay service. A
// MAPPO learner asks for env steps, QMIX and MADDPG for whole episodes; a
// request of the other kind comes from a learner started with another
// config's algorithm under this run id, and is answered with the reason
// (SampleBatch.error) instead of data that learner cannot train on. Pure
// functions; thread-safe.
#pragma once

#include <set>
#include <string>

#include "proto/replay.pb.h"

namespace pse::replay {

// Why a replay serving whole episodes (off-policy) or env steps (on-policy)
// cannot serve `request`, in words for the learner's error and the replay's
// log; "" if it can.
std::string RequestRefusal(const proto::SampleRequest& request, bool whole_episodes);

// The answer to a refused request: its ids, the reason, no chunks.
proto::SampleBatch RefusedBatch(const std::string& run_id, const proto::SampleRequest& request, const std::string& why);

// Learners whose requests were refused: a server logs the first refusal of
// each and counts the rest (a waiting learner re-sends every second). Not
// thread-safe.
class RefusedLearners {
 public:
  // True the first time `learner_id` is refused.
  bool First(const std::string& learner_id) { return learners_.insert(learner_id).second; }

 private:
  std::set<std::string> learners_;
};

}  // namespace pse::replay
