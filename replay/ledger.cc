#include "replay/ledger.h"

#include <string>
#include <utility>

namespace pse::replay {

void LedgerExport::Set(const Ledger& ledger) {
  std::lock_guard<std::mutex> lock(mu_);
  ledger_ = ledger;
}

std::vector<prometheus::MetricFamily> LedgerExport::Collect() const {
  Ledger l;
  {
    std::lock_guard<std::mutex> lock(mu_);
    l = ledger_;
  }
  prometheus::MetricFamily family;
  family.name = "pse_replay_ledger_chunks";
  family.help = "Where the chunks this replay received went (received = the sum of the others).";
  family.type = prometheus::MetricType::Gauge;
  const std::pair<const char*, uint64_t> entries[] = {
      {"received", l.received}, {"rejected", l.rejected}, {"dropped_stale", l.dropped_stale},
      {"dropped_full", l.dropped_full}, {"served", l.served}, {"lost_unsent", l.lost_unsent}, {"queued", l.queued}};
  for (const auto& [entry, value] : entries) {
    prometheus::ClientMetric metric;
    metric.label = {{"entry", entry}};
    metric.gauge.value = static_cast<double>(value);
    family.metric.push_back(std::move(metric));
  }
  return {family};
}

}  // namespace pse::replay
