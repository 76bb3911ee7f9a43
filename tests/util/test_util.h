// Helpers shared by the tests: hermetic bus options, bounded waits, paths of
// the built binaries, and strict logging (an error logged during a test fails it).
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/bus/participant.h"

namespace spdlog::sinks {
class sink;
}

namespace pse::testing {

// A run id and DDS domain of this test process alone, so parallel ctest runs
// never cross-talk (different partitions, and usually different domains).
bus::BusOptions HermeticBusOptions(const std::string& test_name);

// Polls `condition` every 10 ms until it is true or `timeout` passes.
bool WaitUntil(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

// Absolute path of a built binary in the build's bin/ folder.
std::string BinaryPath(const std::string& name);

// Absolute path of a file in the source tree.
std::string SourcePath(const std::string& relative);

// Runs argv[0] (a path, or a name on PATH) until it exits or `timeout`
// passes (then it is killed); stdout and stderr together. RunPse runs the
// built `pse` with `args`.
struct CommandOutcome {
  int exit_code = -1;
  std::string output;
};
CommandOutcome RunCommand(const std::vector<std::string>& argv,
                          std::chrono::milliseconds timeout = std::chrono::milliseconds(60000));
CommandOutcome RunPse(const std::vector<std::string>& args,
                      std::chrono::milliseconds timeout = std::chrono::milliseconds(60000));

// What `pse … --json` prints: the last line of `output`, and the value of
// `"key": number` in a one-line JSON object (a failed expectation, and −1,
// when the key is absent).
std::string LastLine(const std::string& output);
double JsonNumber(const std::string& json, const std::string& key);

// Errors logged so far in this process (spdlog, level error or above), counted
// by the sink MakeErrorCountingSink() returns; test_main installs it.
int LoggedErrorCount();
int AllowedLoggedErrors();
std::shared_ptr<spdlog::sinks::sink> MakeErrorCountingSink();

// Within its scope, up to `n` logged errors are expected and do not fail the test.
class ExpectLoggedErrors {
 public:
  explicit ExpectLoggedErrors(int n);
  ~ExpectLoggedErrors();

 private:
  int previous_;
};

}  // namespace pse::testing
