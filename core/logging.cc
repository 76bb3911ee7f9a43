#include "core/logging.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace pse {

void InitLogging(std::string_view service, std::string_view run_id) {
  auto logger = spdlog::stderr_color_mt(std::string(service) + "-" + std::to_string(::getpid()));
  std::string pattern = "[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] [";
  pattern += std::string(service) + " run=" + std::string(run_id) + "] %v";
  logger->set_pattern(pattern);
  spdlog::set_default_logger(logger);
  if (const char* level = std::getenv("PSE_LOG_LEVEL")) {
    spdlog::set_level(spdlog::level::from_str(level));
  }
}

}  // namespace pse
