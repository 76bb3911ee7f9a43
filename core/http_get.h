// An HTTP GET for reading metrics endpoints (pse up, tests), over cpp-httplib.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace pse {

// Returns the response body (of any status), or "" if the connection fails
// or any of connecting, sending and reading takes longer than `timeout_s`.
std::string HttpGet(const std::string& host, uint16_t port, const std::string& path, int timeout_s = 5);

// The value of the first sample in Prometheus text `body` whose line starts
// with `series` (a name, optionally with its {labels}); nullopt if absent.
std::optional<double> PrometheusValue(const std::string& body, const std::string& series);

// The sum of every sample of metric `name` in `body`, over all its label
// sets; nullopt if it has none.
std::optional<double> PrometheusSum(const std::string& body, const std::string& name);

}  // namespace pse
