#include "core/http_get.h"

#include <httplib.h>

#include <cstdlib>
#include <functional>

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

namespace {

// Calls `each` with the value of every sample in Prometheus text `body` whose
// line starts with `series` followed by a space or its {labels}, in order,
// until `each` returns false.
void ForEachSample(const std::string& body, const std::string& series, const std::function<bool(double)>& each) {
  for (size_t at = body.find(series); at != std::string::npos; at = body.find(series, at + series.size())) {
    const size_t after = at + series.size();
    if ((at != 0 && body[at - 1] != '\n') || after >= body.size() || (body[after] != ' ' && body[after] != '{')) continue;
    const size_t labels_end = body[after] == '{' ? body.find('}', after) : after;
    const size_t space = labels_end == std::string::npos ? labels_end : body.find(' ', labels_end);
    if (space == std::string::npos) return;
    if (!each(std::strtod(body.c_str() + space + 1, nullptr))) return;
  }
}

}  // namespace

std::optional<double> PrometheusValue(const std::string& body, const std::string& series) {
  std::optional<double> first;
  ForEachSample(body, series, [&](double v) {
    first = v;
    return false;
  });
  return first;
}

std::optional<double> PrometheusSum(const std::string& body, const std::string& name) {
  std::optional<double> sum;
  ForEachSample(body, name, [&](double v) {
    sum = sum.value_or(0) + v;
    return true;
  });
  return sum;
}

}  // namespace pse
