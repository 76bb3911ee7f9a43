// A `pse up` cluster started by a test: its output read line by line, the pids
// of the services it started, its output folder and run id.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/process.h"

namespace pse::testing {

struct Cluster {
  std::unique_ptr<ChildProcess> up;
  std::string out, run;
  std::vector<std::string> lines;
  std::map<std::string, pid_t> pids;  // Newest pid per service name.
  std::map<std::string, std::string> logs;  // Newest incarnation's log per service name.
  std::vector<pid_t> all_pids;

  // Reads pse up's output until a line contains `needle` (true) or the timeout.
  bool WaitFor(const std::string& needle, std::chrono::milliseconds timeout);
  void Record(const std::string& line);
  void Drain(std::chrono::milliseconds timeout) { WaitFor("\x01never", timeout); }
  std::string Output() const;
  // The metrics port the newest incarnation of `name` (actor-0, learner, …) printed, 0 if none yet.
  uint16_t MetricsPort(const std::string& name) const;
  // Whether the learner has written a checkpoint of iteration ≥ `iteration`
  // (older ones are pruned: services.keep_checkpoints).
  bool HasCheckpointAtLeast(uint64_t iteration) const;
};

// `pse up` with 2 actors for `duration_s` on `config` (relative to the source
// tree, or absolute), in a fresh folder of the test's temp dir, run id
// "up-NAME-PID", status every second; `extra` flags appended.
Cluster StartCluster(const std::string& name, int duration_s, const std::string& config = "configs/tiny.pbtxt",
                     const std::vector<std::string>& extra = {});

// pse up again in an ended cluster's folder, under its run id: the learner
// resumes from its checkpoints there.
Cluster RestartCluster(const Cluster& ended, int duration_s, const std::string& config = "configs/tiny.pbtxt",
                       const std::vector<std::string>& extra = {});

}  // namespace pse::testing
