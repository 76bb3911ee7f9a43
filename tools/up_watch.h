// What a `pse up` run started, read from its output ("[up] started NAME (pid
// P), log FILE"): every service's current incarnation, the ones before it,
// and their metrics, scraped on demand. pse chaos and pse soak watch a run
// through it.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace pse::tools {

// One process `pse up` started.
struct Incarnation {
  pid_t pid = 0;
  std::string log;
  uint16_t port = 0;      // Its metrics port, once its log names it.
  bool killed = false;    // By the watcher (pse chaos).
  std::string last_body;  // Newest /metrics.
};

// "actor-3" → "actor"; other names are their own role.
std::string RoleOf(const std::string& name);

class UpWatch {
 public:
  // Reads one line of `pse up`'s output; returns the service it started, or "".
  std::string Record(const std::string& line);

  // Scrapes every current incarnation's /metrics once (finding ports from the
  // logs as they appear) and hands each that answered to `each`, its
  // `last_body` set.
  void Scrape(const std::function<void(const std::string& name, Incarnation&)>& each = nullptr);

  // True when every current incarnation answers /healthz.
  bool AllHealthy() const;

  // Processes ever started that are still alive.
  int LeftBehind() const;

  std::map<std::string, Incarnation>& current() { return current_; }
  const std::map<std::string, Incarnation>& current() const { return current_; }
  // Earlier incarnations of a name, oldest first, and the current one last.
  std::vector<Incarnation> Incarnations(const std::string& name) const;
  const std::vector<pid_t>& all_pids() const { return all_pids_; }

 private:
  std::map<std::string, Incarnation> current_;
  std::map<std::string, std::vector<Incarnation>> previous_;
  std::vector<pid_t> all_pids_;
};

}  // namespace pse::tools
