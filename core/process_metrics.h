// Exports the process's memory to Prometheus at scrape time, from
// /proc/self/status:
//   pse_process_resident_bytes       VmRSS, now
//   pse_process_peak_resident_bytes  VmHWM, the most it ever held
// Every service registers it (ServiceContext::StartMetrics), so load and
// chaos runs can check memory bounds from outside.
#pragma once

#include <prometheus/collectable.h>
#include <prometheus/metric_family.h>

#include <cstdint>
#include <vector>

namespace pse {

struct ResidentMemory {
  uint64_t now_bytes = 0;
  uint64_t peak_bytes = 0;
};

// This process's resident memory; zeros if /proc cannot be read.
ResidentMemory ReadResidentMemory();

class ProcessMetrics : public prometheus::Collectable {
 public:
  std::vector<prometheus::MetricFamily> Collect() const override;
};

}  // namespace pse
