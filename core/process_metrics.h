// Exports the process's vitals to Prometheus at scrape time, from /proc/self:
//   pse_process_resident_bytes       VmRSS, now
//   pse_process_peak_resident_bytes  VmHWM, the most it ever held
//   pse_process_threads              Threads
//   pse_process_open_fds             entries of /proc/self/fd
// Every service registers it (ServiceContext::StartMetrics), so load, soak
// and chaos runs can check that nothing grows without bound from outside.
#pragma once

#include <prometheus/collectable.h>
#include <prometheus/metric_family.h>

#include <cstdint>
#include <vector>

namespace pse {

struct ProcessVitals {
  uint64_t resident_bytes = 0;       // VmRSS
  uint64_t peak_resident_bytes = 0;  // VmHWM
  uint64_t threads = 0;
  uint64_t open_fds = 0;
};

// This process's vitals, from one read of /proc/self/status and a count of
// /proc/self/fd; zeros if /proc cannot be read.
ProcessVitals ReadProcessVitals();

class ProcessMetrics : public prometheus::Collectable {
 public:
  std::vector<prometheus::MetricFamily> Collect() const override;
};

}  // namespace pse
