#include "core/bus_metrics.h"

#include <string>

namespace pse {
namespace {

prometheus::MetricFamily Family(prometheus::MetricType type, const std::string& name, const std::string& help,
                                 const std::string& second_label, const std::map<bus::BusStats::Key, uint64_t>& values) {
  prometheus::MetricFamily family;
  family.name = name;
  family.help = help;
  family.type = type;
  for (const auto& [key, value] : values) {
    prometheus::ClientMetric metric;
    metric.label = {{"topic", key.first}, {second_label, key.second}};
    (type == prometheus::MetricType::Gauge ? metric.gauge.value : metric.counter.value) = static_cast<double>(value);
    family.metric.push_back(std::move(metric));
  }
  return family;
}

}  // namespace

std::vector<prometheus::MetricFamily> BusMetrics::Collect() const {
  using prometheus::MetricType;
  return {
      Family(MetricType::Counter, "pse_bus_dropped_total", "Samples received on a topic but dropped, by reason.",
             "reason", stats_->Dropped()),
      Family(MetricType::Counter, "pse_bus_messages_total", "Samples sent, received or timed out, by topic.",
             "direction", stats_->Messages()),
      Family(MetricType::Gauge, "pse_bus_endpoints", "DDS readers and writers this process holds now, by topic.",
             "kind", stats_->Endpoints()),
  };
}

}  // namespace pse
