// Who keeps on-policy acting ahead of the learner. services.prefetch_batches
// (P) batches are stepped before the learner asks for them, so acting
// overlaps learning with a policy lag of P versions; this splits the P
// between the two processes that make it happen.
//
// FIXED batches: the first batch ahead is the learner's own request for its
// next batch, sent as it starts training on this one (SampleRequest.ahead).
// The replay grants actors rounds for that request at once and sends the
// batch while the learner trains, so the learner does not wait for the
// batch's transfer (Reverb's samplers keep requests in flight for the same
// reason); the replay keeps the other P − 1 queued or being stepped.
// FRESH batches take every fresh chunk queued when the learner asks, so the
// learner asks after its update and the replay keeps all P (a round of every
// live actor each).
//
// The learner and the replay both read it from the config, so they agree.
#pragma once

#include <cstdint>

#include "proto/config.pb.h"

namespace pse::replay {

struct PrefetchSplit {
  bool learner_asks_ahead = false;  // The learner's next request goes out before its update.
  uint32_t replay_batches = 0;      // Batches the replay keeps queued or being stepped beyond the requests.
};

inline PrefetchSplit SplitPrefetch(const proto::ExperimentConfig& config) {
  const uint32_t batches = config.services().prefetch_batches();
  PrefetchSplit split;
  split.learner_asks_ahead = batches >= 1 && config.mappo().batch() == proto::MappoConfig::FIXED;
  split.replay_batches = split.learner_asks_ahead ? batches - 1 : batches;
  return split;
}

}  // namespace pse::replay
