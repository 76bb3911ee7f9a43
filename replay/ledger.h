// Where every chunk the on-policy replay received went, as one consistent
// snapshot (the chaos run checks it balances at every scrape):
//
//   received = rejected + dropped_stale + dropped_full + served + lost_unsent + queued
//
// rejected: failed validation or acted with a version ahead of the learner;
// dropped_stale: too old (on arrival or while queued); dropped_full: pushed
// out by services.replay_max_bytes (or alone larger than it); served: in a
// batch a learner was sent; lost_unsent: in a batch whose publish timed out;
// queued: stored now. Exported as pse_replay_ledger_chunks{entry=…}.
#pragma once

#include <prometheus/collectable.h>
#include <prometheus/metric_family.h>

#include <cstdint>
#include <mutex>
#include <vector>

namespace pse::replay {

struct Ledger {
  uint64_t received = 0;
  uint64_t rejected = 0;
  uint64_t dropped_stale = 0;
  uint64_t dropped_full = 0;
  uint64_t served = 0;
  uint64_t lost_unsent = 0;
  uint64_t queued = 0;

  uint64_t Accounted() const { return rejected + dropped_stale + dropped_full + served + lost_unsent + queued; }
  bool Balances() const { return received == Accounted(); }
};

// The replay loop publishes a snapshot once per pass; scrapes read the last
// whole one, never a half-updated mix.
class LedgerExport : public prometheus::Collectable {
 public:
  void Set(const Ledger& ledger);
  std::vector<prometheus::MetricFamily> Collect() const override;

 private:
  mutable std::mutex mu_;
  Ledger ledger_;
};

}  // namespace pse::replay
