// Exports a process's BusStats to Prometheus at scrape time:
//   pse_bus_dropped_total{topic,reason}
//   pse_bus_messages_total{topic,direction="sent"|"received"|"timeout"}
//   pse_bus_endpoints{topic,kind="reader"|"writer"}  (live DDS endpoints)
#pragma once

#include <prometheus/collectable.h>
#include <prometheus/metric_family.h>

#include <memory>
#include <vector>

#include "core/bus/bus_stats.h"

namespace pse {

class BusMetrics : public prometheus::Collectable {
 public:
  explicit BusMetrics(std::shared_ptr<const bus::BusStats> stats) : stats_(std::move(stats)) {}

  std::vector<prometheus::MetricFamily> Collect() const override;

 private:
  std::shared_ptr<const bus::BusStats> stats_;
};

}  // namespace pse
