#include "tools/up_watch.h"

#include <signal.h>

#include <regex>

#include "core/error.h"
#include "core/http_get.h"
#include "core/service.h"

namespace pse::tools {

std::string RoleOf(const std::string& name) { return name.rfind("actor-", 0) == 0 ? "actor" : name; }

std::string UpWatch::Record(const std::string& line) {
  static const std::regex started(R"(\[up\] started (\S+) \(pid (\d+)\), log (\S+))");
  std::smatch m;
  if (!std::regex_search(line, m, started)) return "";
  const std::string name = m[1];
  if (current_.count(name)) previous_[name].push_back(current_[name]);
  current_[name] = Incarnation{std::stoi(m[2]), m[3], 0, false, ""};
  all_pids_.push_back(std::stoi(m[2]));
  return name;
}

void UpWatch::Scrape(const std::function<void(const std::string&, Incarnation&)>& each) {
  for (auto& [name, inc] : current_) {
    if (inc.port == 0) inc.port = MetricsPortFromLog(inc.log);
    if (inc.port == 0) continue;
    std::string body;
    try {
      body = HttpGet("127.0.0.1", inc.port, "/metrics", 2);
    } catch (const Error&) {
      continue;
    }
    if (body.empty()) continue;
    inc.last_body = std::move(body);
    if (each) each(name, inc);
  }
}

bool UpWatch::AllHealthy() const {
  for (const auto& [name, inc] : current_) {
    if (inc.port == 0) return false;
    try {
      if (HttpGet("127.0.0.1", inc.port, "/healthz", 2).find("ok") == std::string::npos) return false;
    } catch (const Error&) {
      return false;
    }
  }
  return !current_.empty();
}

int UpWatch::LeftBehind() const {
  int left = 0;
  for (pid_t pid : all_pids_) left += ::kill(pid, 0) == 0 ? 1 : 0;
  return left;
}

std::vector<Incarnation> UpWatch::Incarnations(const std::string& name) const {
  std::vector<Incarnation> all;
  if (const auto it = previous_.find(name); it != previous_.end()) all = it->second;
  if (const auto it = current_.find(name); it != current_.end()) all.push_back(it->second);
  return all;
}

}  // namespace pse::tools
