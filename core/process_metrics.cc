#include "core/process_metrics.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace pse {
namespace {

prometheus::MetricFamily Gauge(const char* name, const char* help, uint64_t value) {
  prometheus::MetricFamily family;
  family.name = name;
  family.help = help;
  family.type = prometheus::MetricType::Gauge;
  prometheus::ClientMetric metric;
  metric.gauge.value = static_cast<double>(value);
  family.metric.push_back(metric);
  return family;
}

}  // namespace

ProcessVitals ReadProcessVitals() {
  ProcessVitals vitals;
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    std::istringstream fields(line);
    std::string key;
    uint64_t value = 0;
    fields >> key >> value;
    if (key == "VmRSS:") vitals.resident_bytes = value * 1024;  // kB
    if (key == "VmHWM:") vitals.peak_resident_bytes = value * 1024;
    if (key == "Threads:") vitals.threads = value;
  }
  std::error_code error;
  for (std::filesystem::directory_iterator fd("/proc/self/fd", error), end; !error && fd != end; fd.increment(error)) {
    ++vitals.open_fds;
  }
  if (vitals.open_fds > 0) --vitals.open_fds;  // The iterator's own descriptor.
  return vitals;
}

std::vector<prometheus::MetricFamily> ProcessMetrics::Collect() const {
  const ProcessVitals v = ReadProcessVitals();
  return {Gauge("pse_process_resident_bytes", "Resident memory now (VmRSS).", v.resident_bytes),
          Gauge("pse_process_peak_resident_bytes", "Most resident memory held so far (VmHWM).", v.peak_resident_bytes),
          Gauge("pse_process_threads", "Threads of this process.", v.threads),
          Gauge("pse_process_open_fds", "Open file descriptors of this process.", v.open_fds)};
}

}  // namespace pse
