// Serves a process's Prometheus metrics on GET /metrics and its liveness on
// GET /healthz, over one HTTP port.
//
// Services own their metric families in `registry()`; components that keep
// their own stats structs (the bus, say) are exported by adding a Collectable
// that reads them at scrape time. The HTTP side is cpp-httplib (Debian's
// libcpp-httplib): a pool of kWorkers threads, each request bounded by
// kRequestTimeoutS to arrive and to be sent, so idle or slow clients hold a
// worker for at most that long and fewer than kWorkers of them never delay a
// probe. (prometheus-cpp-pull's civetweb server fails to start inside processes
// that also load Debian's LibTorch.) Construction throws pse::Error if the
// address cannot be bound; the destructor stops the server and joins it.
// Thread-safe.
#pragma once

#include <prometheus/collectable.h>
#include <prometheus/registry.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace httplib {
class Server;
}

namespace pse {

class MetricsServer {
 public:
  static constexpr int kWorkers = 16;
  static constexpr int kRequestTimeoutS = 2;

  // Listens on bind_address:port; port 0 picks a free port (logged).
  MetricsServer(const std::string& bind_address, uint16_t port);
  ~MetricsServer();
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;

  uint16_t port() const { return port_; }
  prometheus::Registry& registry() { return *registry_; }

  // Keeps `collectable` alive and scrapes it with the registry.
  void Add(std::shared_ptr<prometheus::Collectable> collectable);

  // The exposition text a scrape returns now.
  std::string Scrape() const;

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  mutable std::mutex mu_;
  std::vector<std::shared_ptr<prometheus::Collectable>> extra_;
  std::unique_ptr<httplib::Server> http_;
  uint16_t port_ = 0;
  std::thread thread_;
};

}  // namespace pse
