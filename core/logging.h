// Process-wide logging set-up: every line names the service and the run id.
//
// Call InitLogging once at the start of main(); spdlog's default logger is then
// thread-safe and writes to stderr with the pattern
//   [2026-12-14 01:02:03.456] [info] [learner run=local] message
#pragma once

#include <string_view>

namespace pse {

void InitLogging(std::string_view service, std::string_view run_id);

}  // namespace pse
