// Where everything a replay received went, as one consistent snapshot (the
// chaos run checks it balances at every scrape). On-policy, in chunks:
//
//   received = rejected + dropped_stale + dropped_full + served + lost_unsent + queued
//
// rejected: failed validation or acted with a version ahead of the learner;
// dropped_stale: too old (on arrival or while queued); dropped_full: pushed
// out by services.replay_max_bytes (or alone larger than it); served: in a
// batch a learner was sent; lost_unsent: in a batch whose publish timed out;
// queued: stored now. Exported as pse_replay_ledger_chunks{entry=…}.
//
// Off-policy, in episodes (a sample does not use an episode up):
//
//   received + restored = rejected + duplicate + overflow + evicted + stored + waiting
//
// restored: taken back from the newest save of the table at start;
// duplicate: an episode the table holds or took already, byte for byte
// (refused: no episode is inserted twice, across restarts too); overflow:
// waiting episodes dropped while the rate limiter held inserts back;
// evicted: pushed out of the table by either bound; stored: in the table
// now; waiting: held back by the limiter now. Exported as
// pse_replay_ledger_episodes{entry=…}.
#pragma once

#include <prometheus/collectable.h>
#include <prometheus/metric_family.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace pse::replay {

// One entry of a ledger: its name and count.
using LedgerEntries = std::vector<std::pair<const char*, uint64_t>>;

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
  LedgerEntries Entries() const;
};

struct EpisodeLedger {
  uint64_t received = 0;
  uint64_t restored = 0;
  uint64_t rejected = 0;
  uint64_t duplicate = 0;
  uint64_t overflow = 0;
  uint64_t evicted = 0;
  uint64_t stored = 0;
  uint64_t waiting = 0;

  uint64_t Accounted() const { return rejected + duplicate + overflow + evicted + stored + waiting; }
  bool Balances() const { return received + restored == Accounted(); }
  LedgerEntries Entries() const;
};

// The replay loop publishes a snapshot once per pass; scrapes read the last
// whole one, never a half-updated mix. `family`: pse_replay_ledger_chunks or
// pse_replay_ledger_episodes.
class LedgerExport : public prometheus::Collectable {
 public:
  LedgerExport(std::string family, std::string help) : family_(std::move(family)), help_(std::move(help)) {}
  void Set(LedgerEntries entries);
  std::vector<prometheus::MetricFamily> Collect() const override;

 private:
  const std::string family_, help_;
  mutable std::mutex mu_;
  LedgerEntries entries_;
};

}  // namespace pse::replay
