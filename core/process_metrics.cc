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

ResidentMemory ReadResidentMemory() {
  ResidentMemory memory;
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    std::istringstream fields(line);
    std::string key;
    uint64_t kib = 0;
    fields >> key >> kib;
    if (key == "VmRSS:") memory.now_bytes = kib * 1024;
    if (key == "VmHWM:") memory.peak_bytes = kib * 1024;
  }
  return memory;
}

ProcessHandles ReadProcessHandles() {
  ProcessHandles handles;
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    if (key == "Threads:") fields >> handles.threads;
  }
  std::error_code error;
  for (std::filesystem::directory_iterator fd("/proc/self/fd", error), end; !error && fd != end; fd.increment(error)) {
    ++handles.open_fds;
  }
  if (handles.open_fds > 0) --handles.open_fds;  // The iterator's own descriptor.
  return handles;
}

std::vector<prometheus::MetricFamily> ProcessMetrics::Collect() const {
  const ResidentMemory memory = ReadResidentMemory();
  const ProcessHandles handles = ReadProcessHandles();
  return {Gauge("pse_process_resident_bytes", "Resident memory now (VmRSS).", memory.now_bytes),
          Gauge("pse_process_peak_resident_bytes", "Most resident memory held so far (VmHWM).", memory.peak_bytes),
          Gauge("pse_process_threads", "Threads of this process.", handles.threads),
          Gauge("pse_process_open_fds", "Open file descriptors of this process.", handles.open_fds)};
}

}  // namespace pse
