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

struct ResidentMemory {
  uint64_t now_bytes = 0;
  uint64_t peak_bytes = 0;
};

// This process's resident memory; zeros if /proc cannot be read.
ResidentMemory ReadResidentMemory();

// This process's threads and open file descriptors; zeros if /proc cannot be read.
struct ProcessHandles {
  uint64_t threads = 0;
  uint64_t open_fds = 0;
};
ProcessHandles ReadProcessHandles();

class ProcessMetrics : public prometheus::Collectable {
 public:
  std::vector<prometheus::MetricFamily> Collect() const override;
};

}  // namespace pse
