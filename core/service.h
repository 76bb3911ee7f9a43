// What every service main() shares: the common flags, logging with the
// service name and run id, the metrics endpoint (bus counters included), the
// bus participant, and a stop flag raised by SIGTERM/SIGINT so that the
// service's loop ends cleanly (Kubernetes sends SIGTERM).
//
//   ServiceContext ctx("replay", argc, argv, /*default_port=*/cfg.services().replay_metrics_port());
//   while (!ctx.stopping()) { ... }
//
// Construction throws pse::Error (bad flags, bad config, busy port); main()
// catches, logs and exits 1. Thread-safe accessors.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "core/bus/participant.h"
#include "core/flags.h"
#include "core/metrics.h"
#include "proto/config.pb.h"

namespace pse {

class ServiceContext {
 public:
  // Flags every service takes: --config FILE (required), --run RUN (overrides
  // run_id), --metrics-port P (overrides the config's), --metrics-bind ADDR,
  // --security-dir DIR (turns DDS Security on; default $PSE_SECURITY_DIR).
  // `extra` lets a service add its own flags before parsing. Returns with
  // help_shown() true if --help was given.
  ServiceContext(const std::string& service, const std::vector<std::string>& args, Flags extra);

  bool help_shown() const { return help_shown_; }
  const proto::ExperimentConfig& config() const { return config_; }
  const Flags& flags() const { return flags_; }
  bus::Participant& bus() { return *participant_; }
  MetricsServer& metrics() { return *metrics_; }

  // Chooses the metrics port: the --metrics-port flag if given, else `configured`.
  void StartMetrics(uint16_t configured);

  bool stopping() const;
  // Sleeps up to `ms`, returning early when a stop signal arrives.
  void SleepFor(int ms) const;

 private:
  Flags flags_;
  bool help_shown_ = false;
  proto::ExperimentConfig config_;
  std::unique_ptr<bus::Participant> participant_;
  std::unique_ptr<MetricsServer> metrics_;
};

// The metrics port a service printed into its log ("metrics_port=P", see
// StartMetrics), 0 if the line is not there yet. For supervisors and tests.
uint16_t MetricsPortFromLog(const std::string& log_path);

// $PSE_SECURITY_DIR, "" if unset: the default of every --security-dir flag,
// so that a container turns DDS Security on by environment (compose, k8s).
std::string SecurityDirFromEnvironment();
// A non-empty `dir` turns bus.security on with that directory.
void UseSecurityDir(const std::string& dir, proto::ExperimentConfig* config);

// Installs the SIGTERM/SIGINT handlers that raise the process-wide stop flag.
void InstallStopHandlers();
bool StopRequested();

}  // namespace pse
