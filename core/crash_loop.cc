#include "core/crash_loop.h"

#include <algorithm>
#include <cmath>

namespace pse {

std::optional<double> CrashLoop::OnExit(double lived_s, const std::string& error) {
  const bool failed = lived_s < options_.healthy_after_s && !error.empty();
  failures_ = failed ? (error == last_error_ ? failures_ : 0) + 1 : 0;
  last_error_ = error;
  if (failures_ >= options_.give_up_after) return std::nullopt;
  if (failures_ <= 1) return 0.0;  // Restart at once: it ran, was killed, or failed for the first time.
  return std::min(options_.max_delay_s, options_.first_delay_s * std::pow(2.0, failures_ - 2));
}

}  // namespace pse
