#include "tests/util/test_util.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/base_sink.h>
#include <unistd.h>

#include <atomic>
#include <mutex>

#include <cstdlib>
#include <thread>

#include "core/process.h"

namespace pse::testing {
namespace {

std::atomic<int> g_errors{0};
std::atomic<int> g_allowed{0};

class CountingSink : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (msg.level >= spdlog::level::err) ++g_errors;
  }
  void flush_() override {}
};

}  // namespace

std::shared_ptr<spdlog::sinks::sink> MakeErrorCountingSink() { return std::make_shared<CountingSink>(); }
int LoggedErrorCount() { return g_errors.load(); }
int AllowedLoggedErrors() { return g_allowed.load(); }
ExpectLoggedErrors::ExpectLoggedErrors(int n) : previous_(g_allowed.exchange(n)) {}
ExpectLoggedErrors::~ExpectLoggedErrors() { g_allowed = previous_; }

bus::BusOptions HermeticBusOptions(const std::string& test_name) {
  bus::BusOptions options;
  options.domain_id = 100 + static_cast<uint32_t>(::getpid() % 120);
  options.run_id = "test-" + test_name + "-" + std::to_string(::getpid());
  options.max_blocking = std::chrono::milliseconds(20000);
  return options;
}

bool WaitUntil(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

CommandOutcome RunPse(const std::vector<std::string>& args, std::chrono::milliseconds timeout) {
  std::vector<std::string> argv = {BinaryPath("pse")};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunCommand(argv, timeout);
}

CommandOutcome RunCommand(const std::vector<std::string>& argv, std::chrono::milliseconds timeout) {
  using std::chrono::milliseconds;
  // Through sh so that stderr joins stdout in the captured pipe.
  std::string command = "exec";
  for (const auto& a : argv) command += " '" + a + "'";
  command += " 2>&1";
  ChildProcess child({"/bin/sh", "-c", command}, SpawnOptions::CapturingStdout());
  CommandOutcome outcome;
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  // Until EOF (the child closed stdout) or the deadline.
  while (std::chrono::steady_clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - std::chrono::steady_clock::now());
    if (!child.ReadLine(&line, left)) break;
    outcome.output += line + "\n";
  }
  outcome.exit_code = child.Wait(milliseconds(5000)).value_or(-1);
  return outcome;
}

std::string LastLine(const std::string& output) {
  const size_t end = output.find_last_not_of('\n');
  const size_t begin = output.rfind('\n', end);
  return output.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

double JsonNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": ");
  EXPECT_NE(at, std::string::npos) << key << " in " << json;
  return at == std::string::npos ? -1 : std::stod(json.substr(at + key.size() + 4));
}

std::string BinaryPath(const std::string& name) {
  // Tests and the binaries they start share bin/; ctest also sets PSE_BIN_DIR.
  const char* dir = std::getenv("PSE_BIN_DIR");
  if (dir != nullptr) return std::string(dir) + "/" + name;
  const std::string self = SelfExecutable();
  return self.substr(0, self.rfind('/')) + "/" + name;
}

std::string SourcePath(const std::string& relative) {
  const char* dir = std::getenv("PSE_SOURCE_DIR");
  return std::string(dir ? dir : PSE_DEFAULT_SOURCE_DIR) + "/" + relative;
}

}  // namespace pse::testing
