#include "core/metrics.h"

#include <gtest/gtest.h>
#include <prometheus/counter.h>

#include "core/bus_metrics.h"
#include "core/error.h"
#include "core/http_get.h"

namespace pse {
namespace {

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

TEST(MetricsTest, HealthzAnswersOkAndOtherPathsAreNotFound) {
  MetricsServer server("127.0.0.1", 0);
  EXPECT_EQ(HttpGet("127.0.0.1", server.port(), "/healthz"), "ok\n");
  EXPECT_NE(HttpGet("127.0.0.1", server.port(), "/nothing").find("not found"), std::string::npos);
}

TEST(MetricsTest, BusyPortIsAClearError) {
  MetricsServer first("127.0.0.1", 0);
  EXPECT_THROW(MetricsServer("127.0.0.1", first.port()), Error);
}

}  // namespace
}  // namespace pse
