// A supervisor's answer to a child that keeps dying the same way,
// Kubernetes' crash-loop back-off in small: a child that exits soon after its
// start with the same error as the time before counts one more failure in a
// row (a child that ran a while, was killed without an error, or failed
// another way starts the count again); the first is restarted at once, each
// after it after a delay that doubles, and after `give_up_after` in a row
// it is not restarted, so a process that cannot start (a learner refusing
// another run's checkpoint) stops instead of restarting every second
// forever, while chaos's kills restart at once. Pure; not thread-safe.
#pragma once

#include <optional>
#include <string>

namespace pse {

struct CrashLoopOptions {
  double healthy_after_s = 10;  // A child that lived this long was not crash-looping.
  int give_up_after = 5;        // Failures in a row; then no restart.
  double first_delay_s = 0.5;   // The second failure's restart delay, doubled per failure after it…
  double max_delay_s = 8;       // …up to this.
};

class CrashLoop {
 public:
  explicit CrashLoop(CrashLoopOptions options = {}) : options_(options) {}

  // The child exited after running `lived_s` with `error` (its last error
  // line; empty: none, as when it was killed): seconds to wait before
  // starting it again, or nullopt: give up on it.
  std::optional<double> OnExit(double lived_s, const std::string& error);
  int failures_in_a_row() const { return failures_; }

 private:
  CrashLoopOptions options_;
  int failures_ = 0;
  std::string last_error_;
};

}  // namespace pse
