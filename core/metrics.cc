#include "core/metrics.h"

#include <spdlog/spdlog.h>

#include "core/error.h"

namespace pse {

MetricsServer::MetricsServer(const std::string& bind_address, uint16_t port)
    : registry_(std::make_shared<prometheus::Registry>()) {
  const std::string address = bind_address + ":" + std::to_string(port);
  try {
    exposer_ = std::make_unique<prometheus::Exposer>(address, /*num_threads=*/1);
  } catch (const std::exception& e) {
    throw Error("metrics: cannot listen on " + address + ": " + e.what());
  }
  const std::vector<int> ports = exposer_->GetListeningPorts();
  if (ports.empty()) throw Error("metrics: no listening port on " + address);
  port_ = static_cast<uint16_t>(ports.front());
  exposer_->RegisterCollectable(registry_);
  spdlog::info("metrics: serving http://{}:{}/metrics", bind_address, port_);
}

void MetricsServer::Add(std::shared_ptr<prometheus::Collectable> collectable) {
  exposer_->RegisterCollectable(collectable);
  extra_.push_back(std::move(collectable));
}

}  // namespace pse
