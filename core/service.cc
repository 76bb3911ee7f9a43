#include "core/service.h"

#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "core/bus_metrics.h"
#include "core/config/config.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/memory.h"
#include "core/process_metrics.h"

namespace pse {
namespace {

std::atomic<bool> g_stop{false};

void OnStopSignal(int) { g_stop.store(true); }

}  // namespace

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

bool StopRequested() { return g_stop.load(); }

std::string SecurityDirFromEnvironment() {
  const char* dir = std::getenv("PSE_SECURITY_DIR");
  return dir == nullptr ? "" : dir;
}

void UseSecurityDir(const std::string& dir, proto::ExperimentConfig* config) {
  if (!dir.empty()) config->mutable_bus()->mutable_security()->set_directory(dir);
}

ServiceContext::ServiceContext(const std::string& service, const std::vector<std::string>& args, Flags extra)
    : flags_(std::move(extra)) {
  flags_.String("config", "", "experiment config (required)")
      .String("run", "", "run id (overrides the config's run_id)")
      .Int("metrics-port", -1, "Prometheus port (overrides the config; 0 picks a free one)")
      .String("metrics-bind", "127.0.0.1", "address the metrics endpoint listens on")
      .String("security-dir", SecurityDirFromEnvironment(),
              "DDS Security material (pse security init); turns bus.security on (default: $PSE_SECURITY_DIR)");
  if (!flags_.Parse(args)) {
    help_shown_ = true;
    return;
  }
  if (flags_.GetString("config").empty()) throw Error("--config is required (see --help)");
  config_ = config::LoadConfig(flags_.GetString("config"));
  config::CheckServicesCanRun(config_);
  if (!flags_.GetString("run").empty()) config_.set_run_id(flags_.GetString("run"));
  UseSecurityDir(flags_.GetString("security-dir"), &config_);
  TuneAllocatorForLargeMessages();
  InitLogging(service, config_.run_id());
  InstallStopHandlers();
  participant_ = std::make_unique<bus::Participant>(bus::BusOptionsFromConfig(config_, service));
}

void ServiceContext::StartMetrics(uint16_t configured) {
  const int64_t flag = flags_.GetInt("metrics-port");
  const uint16_t port = flag >= 0 ? static_cast<uint16_t>(flag) : configured;
  metrics_ = std::make_unique<MetricsServer>(flags_.GetString("metrics-bind"), port);
  metrics_->Add(std::make_shared<BusMetrics>(participant_->shared_stats()));
  metrics_->Add(std::make_shared<ProcessMetrics>());
  // Machine-readable for `pse up` and tests: the port actually bound.
  std::printf("metrics_port=%u\n", static_cast<unsigned>(metrics_->port()));
  std::fflush(stdout);
}

uint16_t MetricsPortFromLog(const std::string& log_path) {
  std::ifstream in(log_path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("metrics_port=", 0) == 0) return static_cast<uint16_t>(std::stoi(line.substr(13)));
  }
  return 0;
}

bool ServiceContext::stopping() const { return StopRequested(); }

void ServiceContext::SleepFor(int ms) const {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (!StopRequested() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(ms, 20)));
  }
}

}  // namespace pse
