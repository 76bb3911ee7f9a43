// A child process started by fork/exec, owned by one object: `pse up` runs
// services with it and tests run peers with it.
//
// The child gets PR_SET_PDEATHSIG(SIGTERM), so it never outlives its parent.
// The destructor kills (SIGKILL) and reaps a child that is still running, so
// no process is left behind. Not thread-safe.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace pse {

struct SpawnOptions {
  bool capture_stdout = false;                 // Read it with ReadLine().
  std::string stdout_file;                     // Else, if set: stdout and stderr go to this file.
  std::vector<std::string> extra_env;          // "NAME=value" entries added to ours (replacing a NAME we have).

  static SpawnOptions CapturingStdout() {
    SpawnOptions o;
    o.capture_stdout = true;
    return o;
  }
};

class ChildProcess {
 public:
  // Starts argv[0] (a path) with argv. Throws pse::Error if it cannot start.
  ChildProcess(const std::vector<std::string>& argv, const SpawnOptions& options = {});
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }

  // Reads one line of captured stdout (without '\n'). False on timeout or EOF.
  bool ReadLine(std::string* line, std::chrono::milliseconds timeout);

  // Reads lines until one contains `needle` (stored in *line if given).
  bool WaitForLine(const std::string& needle, std::chrono::milliseconds timeout,
                   std::string* line = nullptr);

  // Sends a signal; no-op once the child was reaped.
  void Signal(int signal);

  // Waits for the child to exit; returns its wait status code as ExitCode
  // describes it, or nullopt on timeout.
  std::optional<int> Wait(std::chrono::milliseconds timeout);

  // SIGTERM, then SIGKILL after `grace`; returns the exit code.
  int Stop(std::chrono::milliseconds grace = std::chrono::milliseconds(5000));

  bool running();

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  std::string buffer_;
  std::optional<int> exit_code_;
};

// Exit code of a waitpid() status: the exit status, or 128 + signal number.
int ExitCode(int wait_status);

// Path of the running executable (/proc/self/exe).
std::string SelfExecutable();

}  // namespace pse
