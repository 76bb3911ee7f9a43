// The replay servers' stats as Prometheus series: the one place the replay's
// metrics are named. Both servers (on-policy FIFO, off-policy table) export
// the shared names, so that dashboards read the same series for both; each
// adds its own (the on-policy server's env-step accounting, credit and
// ledger; the off-policy table's limiter and its saves to disk). Counters advance by what the
// stats gained since the last export.
#pragma once

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/registry.h>

#include <map>
#include <memory>
#include <string>

#include "replay/ledger.h"
#include "replay/offpolicy_server.h"
#include "replay/onpolicy_server.h"

namespace pse::replay {

class ReplayMetrics {
 public:
  enum class Kind { kOnPolicy, kOffPolicy };
  ReplayMetrics(prometheus::Registry& registry, Kind kind);

  void Export(const OnPolicyServerStats& s);
  void Export(const OffPolicyServerStats& s);
  // pse_replay_ledger_chunks (on-policy) or _episodes (off-policy): a snapshot
  // scrapes read whole; add it to the exposer.
  std::shared_ptr<LedgerExport> ledger() const { return ledger_; }

 private:
  struct Exported {  // What the counters already carry.
    std::map<std::string, uint64_t> rejected;
    OnPolicyStats buffer;
    uint64_t received_steps = 0, rejected_steps = 0, batches = 0, served = 0, rounds = 0, written_off = 0;
    uint64_t settle_restarts = 0;
    uint64_t inserted = 0, overflow = 0, insert_waits = 0, sample_waits = 0, evicted = 0;
    UnservedRequests requests;
    uint64_t saves = 0, save_failures = 0;
  };
  void Rejected(const std::map<std::string, uint64_t>& by_reason);
  void Requests(const UnservedRequests& r);

  prometheus::Family<prometheus::Counter>& dropped_;  // By reason.
  prometheus::Counter& inserts_;
  prometheus::Counter& served_;
  prometheus::Counter& batches_;
  prometheus::Counter& requests_refused_;
  prometheus::Family<prometheus::Counter>& requests_dropped_;  // By reason.
  prometheus::Family<prometheus::Gauge>& size_;  // By unit.
  // Registered for one kind only (null for the other).
  prometheus::Family<prometheus::Counter>* steps_ = nullptr;   // On-policy: env steps, by entry.
  prometheus::Gauge* credit_actors_ = nullptr;
  prometheus::Gauge* credit_outstanding_ = nullptr;
  prometheus::Counter* credit_rounds_ = nullptr;
  prometheus::Counter* credit_written_off_ = nullptr;
  prometheus::Counter* credit_settle_restarts_ = nullptr;
  prometheus::Family<prometheus::Counter>* limiter_waits_ = nullptr;
  prometheus::Family<prometheus::Counter>* table_saves_ = nullptr;  // By result.
  prometheus::Gauge* table_save_seconds_ = nullptr;
  prometheus::Gauge* table_restored_ = nullptr;
  std::shared_ptr<LedgerExport> ledger_;
  Exported exported_;
};

}  // namespace pse::replay
