// Serves a process's Prometheus metrics on /metrics of one HTTP port.
//
// Services own their metric families in `registry()`; components that keep
// their own stats structs (the bus, say) are exported by adding a Collectable
// that reads them at scrape time. Construction throws pse::Error if the port
// cannot be bound. Thread-safe.
#pragma once

#include <prometheus/collectable.h>
#include <prometheus/exposer.h>
#include <prometheus/registry.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pse {

class MetricsServer {
 public:
  // Listens on bind_address:port; port 0 picks a free port (logged).
  MetricsServer(const std::string& bind_address, uint16_t port);

  uint16_t port() const { return port_; }
  prometheus::Registry& registry() { return *registry_; }

  // Keeps `collectable` alive and scrapes it with the registry.
  void Add(std::shared_ptr<prometheus::Collectable> collectable);

 private:
  std::unique_ptr<prometheus::Exposer> exposer_;
  std::shared_ptr<prometheus::Registry> registry_;
  std::vector<std::shared_ptr<prometheus::Collectable>> extra_;
  uint16_t port_ = 0;
};

}  // namespace pse
