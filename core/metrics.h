// Serves a process's Prometheus metrics on GET /metrics of one HTTP port.
//
// Services own their metric families in `registry()`; components that keep
// their own stats structs (the bus, say) are exported by adding a Collectable
// that reads them at scrape time. The HTTP side is a small server of our own
// (one thread, one connection at a time, text exposition format): the
// civetweb server that prometheus-cpp-pull brings fails to start inside
// processes that also load Debian's LibTorch. Construction throws pse::Error
// if the address cannot be bound; the destructor stops and joins the thread.
// Thread-safe.
#pragma once

#include <prometheus/collectable.h>
#include <prometheus/registry.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace pse {

class MetricsServer {
 public:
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
  void Serve();

  std::shared_ptr<prometheus::Registry> registry_;
  mutable std::mutex mu_;
  std::vector<std::shared_ptr<prometheus::Collectable>> extra_;
  int listen_fd_ = -1;
  uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace pse
