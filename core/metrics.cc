#include "core/metrics.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <prometheus/text_serializer.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <chrono>

#include "core/error.h"

namespace pse {
namespace {

constexpr char kExpositionType[] = "text/plain; version=0.0.4";

}  // namespace

MetricsServer::MetricsServer(const std::string& bind_address, uint16_t port)
    : registry_(std::make_shared<prometheus::Registry>()), http_(std::make_unique<httplib::Server>()) {
  in_addr parsed{};
  if (::inet_pton(AF_INET, bind_address.c_str(), &parsed) != 1) {
    throw Error("metrics: '" + bind_address + "' is not an IPv4 address");
  }
  httplib::Server& s = *http_;
  s.new_task_queue = [] { return new httplib::ThreadPool(kWorkers); };
  s.set_read_timeout(kRequestTimeoutS, 0);
  s.set_write_timeout(kRequestTimeoutS, 0);
  s.set_keep_alive_timeout(kRequestTimeoutS);
  s.set_payload_max_length(64 * 1024);  // Only GETs are served.
  // httplib's default also sets SO_REUSEPORT, which lets a second server bind
  // a busy port and share its connections silently; SO_REUSEADDR only.
  const auto reuse_address_only = [](socket_t sock) {
    const int one = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  };
  int listen_fd = -1;  // Caught during the bind below, for the backlog.
  s.set_socket_options([&listen_fd, reuse_address_only](socket_t sock) {
    reuse_address_only(sock);
    listen_fd = sock;
  });
  s.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(Scrape(), kExpositionType);
  });
  s.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {  // Liveness: the process serves.
    res.set_content("ok\n", kExpositionType);
  });
  s.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.status == 404) res.set_content("not found: try /metrics or /healthz\n", kExpositionType);
  });
  const int bound = port == 0 ? s.bind_to_any_port(bind_address) : (s.bind_to_port(bind_address, port) ? port : -1);
  if (bound <= 0) {
    throw Error("metrics: cannot listen on " + bind_address + ":" + std::to_string(port) +
                ": the address is in use or not this machine's");
  }
  port_ = static_cast<uint16_t>(bound);
  s.set_socket_options(reuse_address_only);  // The server keeps it: no reference to this frame's listen_fd.
  // httplib listens with a backlog of 5: a burst of connections (stalled
  // clients, then a probe) would overflow it and the probe's SYN wait 1 s
  // for its retry. listen() again raises the backlog on the same socket.
  if (listen_fd >= 0) ::listen(listen_fd, SOMAXCONN);
  thread_ = std::thread([this] { http_->listen_after_bind(); });
  for (int i = 0; i < 2000 && !http_->is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  spdlog::info("metrics: serving http://{}:{}/metrics", bind_address, port_);
}

MetricsServer::~MetricsServer() {
  http_->stop();  // The constructor waited until it runs: before, stop() does nothing.
  if (thread_.joinable()) thread_.join();
}

void MetricsServer::Add(std::shared_ptr<prometheus::Collectable> collectable) {
  std::lock_guard<std::mutex> lock(mu_);
  extra_.push_back(std::move(collectable));
}

std::string MetricsServer::Scrape() const {
  std::vector<prometheus::MetricFamily> families = registry_->Collect();
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& c : extra_) {
      auto more = c->Collect();
      families.insert(families.end(), more.begin(), more.end());
    }
  }
  return prometheus::TextSerializer().Serialize(families);
}

}  // namespace pse
