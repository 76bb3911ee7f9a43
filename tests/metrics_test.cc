#include "core/metrics.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <prometheus/counter.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "core/bus_metrics.h"
#include "core/error.h"
#include "core/http_get.h"
#include "core/process_metrics.h"

namespace pse {
namespace {

// A client that connects to 127.0.0.1:port, sends `partial` (maybe nothing)
// and then waits: an idle or slow client.
class StalledClient {
 public:
  StalledClient(uint16_t port, const std::string& partial) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
    if (connected_ && !partial.empty()) ::send(fd_, partial.data(), partial.size(), MSG_NOSIGNAL);
  }
  ~StalledClient() { ::close(fd_); }
  StalledClient(const StalledClient&) = delete;
  StalledClient& operator=(const StalledClient&) = delete;
  bool connected() const { return connected_; }

 private:
  int fd_;
  bool connected_ = false;
};

TEST(MetricsTest, PortZeroPicksAFreePortAndServesRegistryAndBusStats) {
  MetricsServer server("127.0.0.1", 0);
  ASSERT_GT(server.port(), 0);
  auto& family = prometheus::BuildCounter().Name("pse_test_things_total").Help("t").Register(server.registry());
  family.Add({}).Increment(5);
  auto stats = std::make_shared<bus::BusStats>();
  stats->RecordDrop("pse_trajectories", bus::drop_reason::kParseError, "test");
  stats->RecordDrop("pse_trajectories", bus::drop_reason::kParseError, "test");
  stats->RecordSent("pse_weights", 3);
  server.Add(std::make_shared<BusMetrics>(stats));

  const std::string body = HttpGet("127.0.0.1", server.port(), "/metrics");
  EXPECT_NE(body.find("pse_test_things_total 5"), std::string::npos) << body;
  EXPECT_NE(body.find("pse_bus_dropped_total{topic=\"pse_trajectories\",reason=\"parse_error\"} 2"),
            std::string::npos)
      << body;
  EXPECT_NE(body.find("pse_bus_messages_total{topic=\"pse_weights\",direction=\"sent\"} 3"),
            std::string::npos)
      << body;
}

// What a soak watches (pse soak): threads and open descriptors follow the
// process, and endpoint gauges follow the readers and writers alive now.
// The handles are counted in-process: a scrape's own connection may still be
// open on the server's side when the next scrape counts descriptors.
TEST(MetricsTest, ProcessVitalsAndLiveEndpointsFollowWhatTheProcessHolds) {
  const ProcessVitals before = ReadProcessVitals();
  EXPECT_GE(before.threads, 1u);
  EXPECT_GE(before.open_fds, 3u) << "stdio";
  EXPECT_GT(before.resident_bytes, 0u);
  EXPECT_GE(before.peak_resident_bytes, before.resident_bytes);
  std::thread extra([] { std::this_thread::sleep_for(std::chrono::milliseconds(500)); });
  int fresh[2];
  ASSERT_EQ(::pipe(fresh), 0);
  const ProcessVitals after = ReadProcessVitals();
  extra.join();
  ::close(fresh[0]);
  ::close(fresh[1]);
  EXPECT_EQ(after.threads, before.threads + 1);
  EXPECT_EQ(after.open_fds, before.open_fds + 2);

  MetricsServer server("127.0.0.1", 0);
  server.Add(std::make_shared<ProcessMetrics>());
  auto stats = std::make_shared<bus::BusStats>();
  server.Add(std::make_shared<BusMetrics>(stats));
  stats->RecordEndpoint("pse_weights", "reader", +1);
  stats->RecordEndpoint("pse_weights", "writer", +1);
  stats->RecordEndpoint("pse_trajectories", "writer", +1);
  stats->RecordEndpoint("pse_trajectories", "writer", +1);
  const std::string first = HttpGet("127.0.0.1", server.port(), "/metrics");
  EXPECT_EQ(PrometheusSum(first, "pse_bus_endpoints"), 4.0) << first;
  EXPECT_EQ(PrometheusValue(first, "pse_bus_endpoints{topic=\"pse_trajectories\",kind=\"writer\"}"), 2.0) << first;
  EXPECT_GE(PrometheusValue(first, "pse_process_threads").value_or(0), 2) << "this thread and the server's";
  EXPECT_GE(PrometheusValue(first, "pse_process_open_fds").value_or(0), 4) << "stdio and the listening socket";
  stats->RecordEndpoint("pse_trajectories", "writer", -1);
  const std::string second = HttpGet("127.0.0.1", server.port(), "/metrics");
  EXPECT_EQ(PrometheusSum(second, "pse_bus_endpoints"), 3.0) << second;
  EXPECT_FALSE(PrometheusSum(second, "pse_no_such_metric").has_value());
}

TEST(MetricsTest, HealthzAnswersOkAndOtherPathsAreNotFound) {
  MetricsServer server("127.0.0.1", 0);
  EXPECT_EQ(HttpGet("127.0.0.1", server.port(), "/healthz"), "ok\n");
  EXPECT_NE(HttpGet("127.0.0.1", server.port(), "/nothing").find("not found"), std::string::npos);
}

// Four idle connections used to make /healthz time out three times in a row
// (one connection at a time): a liveness probe would have restarted the pod.
TEST(MetricsTest, IdleAndSlowClientsDoNotStarveHealthzOrMetrics) {
  MetricsServer server("127.0.0.1", 0);
  prometheus::BuildCounter().Name("pse_test_probe_total").Help("t").Register(server.registry()).Add({}).Increment();
  std::vector<std::unique_ptr<StalledClient>> stalled;
  for (int i = 0; i < 4; ++i) stalled.push_back(std::make_unique<StalledClient>(server.port(), ""));
  stalled.push_back(std::make_unique<StalledClient>(server.port(), "GET /metrics HTTP/1.1\r\nHo"));
  stalled.push_back(std::make_unique<StalledClient>(server.port(), "GE"));
  for (const auto& c : stalled) ASSERT_TRUE(c->connected());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(HttpGet("127.0.0.1", server.port(), "/healthz", /*timeout_s=*/1), "ok\n") << "probe " << i;
    EXPECT_NE(HttpGet("127.0.0.1", server.port(), "/metrics", 1).find("pse_test_probe_total 1"), std::string::npos) << "scrape " << i;
  }
}

// More stalled clients than workers hold the server for at most one request
// timeout each round; it then answers again.
TEST(MetricsTest, AFloodOfIdleClientsDelaysAProbeOnlyByTheRequestTimeout) {
  MetricsServer server("127.0.0.1", 0);
  std::vector<std::unique_ptr<StalledClient>> stalled;
  for (int i = 0; i < 2 * MetricsServer::kWorkers; ++i) {
    stalled.push_back(std::make_unique<StalledClient>(server.port(), ""));
  }
  const int bound = 3 * MetricsServer::kRequestTimeoutS + 1;
  EXPECT_EQ(HttpGet("127.0.0.1", server.port(), "/healthz", bound), "ok\n");
}

TEST(MetricsTest, BusyPortIsAClearError) {
  MetricsServer first("127.0.0.1", 0);
  EXPECT_THROW(MetricsServer("127.0.0.1", first.port()), Error);
}

}  // namespace
}  // namespace pse
