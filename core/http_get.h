// A minimal HTTP/1.0 GET, for reading metrics endpoints (pse up, tests).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace pse {

// Returns the response body, or "" if the connection fails. Bounded by a 5 s timeout.
std::string HttpGet(const std::string& host, uint16_t port, const std::string& path);

// The value of the first sample in Prometheus text `body` whose line starts
// with `series` (a name, optionally with its {labels}); nullopt if absent.
std::optional<double> PrometheusValue(const std::string& body, const std::string& series);

}  // namespace pse
