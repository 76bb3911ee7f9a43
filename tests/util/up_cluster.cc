#include "tests/util/up_cluster.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <regex>

#include "core/service.h"
#include "tests/util/test_util.h"

namespace pse::testing {

bool Cluster::WaitFor(const std::string& needle, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::string line;
  while (std::chrono::steady_clock::now() < deadline) {
    if (!up->ReadLine(&line, std::chrono::milliseconds(200))) continue;
    Record(line);
    if (line.find(needle) != std::string::npos) return true;
  }
  return false;
}

void Cluster::Record(const std::string& line) {
  lines.push_back(line);
  static const std::regex started(R"(\[up\] started (\S+) \(pid (\d+)\)(, log (\S+))?)");
  std::smatch m;
  if (std::regex_search(line, m, started)) {
    pids[m[1]] = std::stoi(m[2]);
    all_pids.push_back(std::stoi(m[2]));
    if (m[4].matched) logs[m[1]] = m[4];
  }
}

std::string Cluster::Output() const {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

uint16_t Cluster::MetricsPort(const std::string& name) const {
  const auto it = logs.find(name);
  return MetricsPortFromLog(it != logs.end() ? it->second : out + "/logs/" + name + ".log");
}

bool Cluster::HasCheckpointAtLeast(uint64_t iteration) const {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(out + "/checkpoints", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("ckpt-", 0) != 0 || e.path().extension() != ".pb") continue;
    if (std::stoull(name.substr(5, name.size() - 8)) >= iteration) return true;
  }
  return false;
}

namespace {

Cluster Launch(const std::string& run, const std::string& out, int duration_s, const std::string& config,
               const std::vector<std::string>& extra) {
  Cluster c;
  c.run = run;
  c.out = out;
  const std::string config_path = config.front() == '/' ? config : SourcePath(config);
  std::vector<std::string> argv = {BinaryPath("pse"), "up", "--config", config_path, "--actors", "2",
                                   "--duration", std::to_string(duration_s), "--out", c.out, "--run", c.run,
                                   "--status-period", "1", "--steps", "0"};  // Until --duration: no budget.
  argv.insert(argv.end(), extra.begin(), extra.end());
  c.up = std::make_unique<ChildProcess>(argv, SpawnOptions::CapturingStdout());
  return c;
}

}  // namespace

Cluster StartCluster(const std::string& name, int duration_s, const std::string& config,
                     const std::vector<std::string>& extra) {
  const std::string run = "up-" + name + "-" + std::to_string(::getpid());
  const std::string out = ::testing::TempDir() + "/" + run;
  std::filesystem::remove_all(out);
  return Launch(run, out, duration_s, config, extra);
}

Cluster RestartCluster(const Cluster& ended, int duration_s, const std::string& config,
                       const std::vector<std::string>& extra) {
  return Launch(ended.run, ended.out, duration_s, config, extra);
}

}  // namespace pse::testing
