// A minimal HTTP/1.0 GET over loopback for tests (metrics endpoints).
#pragma once

#include <cstdint>
#include <string>

namespace pse::testing {

// Returns the response body, or "" if the connection fails. Bounded by a 5 s timeout.
std::string HttpGet(const std::string& host, uint16_t port, const std::string& path);

}  // namespace pse::testing
