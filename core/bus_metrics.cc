#include "core/bus_metrics.h"

#include <string>

namespace pse {
namespace {

prometheus::MetricFamily CounterFamily(const std::string& name, const std::string& help,
                                       const std::string& second_label,
                                       const std::map<bus::BusStats::Key, uint64_t>& counters) {
  prometheus::MetricFamily family;
  family.name = name;
  family.help = help;
  family.type = prometheus::MetricType::Counter;
  for (const auto& [key, value] : counters) {
    prometheus::ClientMetric metric;
    metric.label = {{"topic", key.first}, {second_label, key.second}};
    metric.counter.value = static_cast<double>(value);
    family.metric.push_back(std::move(metric));
  }
  return family;
}

}  // namespace

std::vector<prometheus::MetricFamily> BusMetrics::Collect() const {
  return {
      CounterFamily("pse_bus_dropped_total",
                    "Samples received on a topic but dropped, by reason.", "reason",
                    stats_->Dropped()),
      CounterFamily("pse_bus_messages_total", "Samples sent, received or timed out, by topic.",
                    "direction", stats_->Messages()),
  };
}

}  // namespace pse
