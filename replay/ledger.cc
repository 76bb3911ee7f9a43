#include "replay/ledger.h"

namespace pse::replay {

LedgerEntries Ledger::Entries() const {
  return {{"received", received},         {"rejected", rejected}, {"dropped_stale", dropped_stale},
          {"dropped_full", dropped_full}, {"served", served},     {"lost_unsent", lost_unsent},
          {"queued", queued}};
}

LedgerEntries EpisodeLedger::Entries() const {
  return {{"received", received}, {"restored", restored}, {"rejected", rejected}, {"duplicate", duplicate},
          {"overflow", overflow}, {"evicted", evicted},   {"stored", stored},     {"waiting", waiting}};
}

void LedgerExport::Set(LedgerEntries entries) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_ = std::move(entries);
}

std::vector<prometheus::MetricFamily> LedgerExport::Collect() const {
  LedgerEntries entries;
  {
    std::lock_guard<std::mutex> lock(mu_);
    entries = entries_;
  }
  prometheus::MetricFamily family;
  family.name = family_;
  family.help = help_;
  family.type = prometheus::MetricType::Gauge;
  for (const auto& [entry, value] : entries) {
    prometheus::ClientMetric metric;
    metric.label = {{"entry", entry}};
    metric.gauge.value = static_cast<double>(value);
    family.metric.push_back(std::move(metric));
  }
  return {family};
}

}  // namespace pse::replay
