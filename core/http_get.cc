#include "core/http_get.h"

#include <httplib.h>

#include <cstdlib>

namespace pse {

std::string HttpGet(const std::string& host, uint16_t port, const std::string& path, int timeout_s) {
  httplib::Client client(host, port);
  client.set_connection_timeout(timeout_s, 0);
  client.set_read_timeout(timeout_s, 0);
  client.set_write_timeout(timeout_s, 0);
  client.set_keep_alive(false);
  const httplib::Result res = client.Get(path.c_str());
  return res ? res->body : "";
}

std::optional<double> PrometheusValue(const std::string& body, const std::string& series) {
  size_t at = 0;
  while ((at = body.find(series, at)) != std::string::npos) {
    const bool line_start = at == 0 || body[at - 1] == '\n';
    const size_t after = at + series.size();
    if (line_start && after < body.size() && (body[after] == ' ' || body[after] == '{')) {
      const size_t space = body.find(' ', after);
      if (space != std::string::npos) return std::strtod(body.c_str() + space + 1, nullptr);
    }
    at = after;
  }
  return std::nullopt;
}

std::optional<double> PrometheusSum(const std::string& body, const std::string& name) {
  std::optional<double> sum;
  for (size_t at = 0; (at = body.find(name, at)) != std::string::npos; at += name.size()) {
    const size_t after = at + name.size();
    if ((at != 0 && body[at - 1] != '\n') || after >= body.size() || (body[after] != ' ' && body[after] != '{')) continue;
    const size_t end = body.find('\n', after);
    const std::string line = body.substr(after, end == std::string::npos ? std::string::npos : end - after);
    const size_t labels_end = line[0] == '{' ? line.find('}') : 0;
    const size_t space = line.find(' ', labels_end == std::string::npos ? 0 : labels_end);
    if (space == std::string::npos) continue;
    sum = sum.value_or(0) + std::strtod(line.c_str() + space + 1, nullptr);
  }
  return sum;
}

}  // namespace pse
