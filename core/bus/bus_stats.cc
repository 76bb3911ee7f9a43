#include "core/bus/bus_stats.h"

#include <algorithm>

#include <spdlog/spdlog.h>

namespace pse::bus {

void BusStats::Add(std::map<Key, uint64_t>& counters, std::string_view topic,
                   std::string_view what, uint64_t n) {
  std::lock_guard<std::mutex> lock(mu_);
  counters[Key(std::string(topic), std::string(what))] += n;
}

void BusStats::RecordDrop(std::string_view topic, std::string_view reason,
                          std::string_view detail) {
  bool first = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    uint64_t& count = dropped_[Key(std::string(topic), std::string(reason))];
    first = (count == 0);
    ++count;
  }
  if (first) {
    spdlog::warn("bus: dropped a sample on topic '{}' ({}): {}; further drops for this cause "
                 "are counted in pse_bus_dropped_total only",
                 topic, reason, detail);
  }
}

void BusStats::RecordSent(std::string_view topic, uint64_t n) { Add(messages_, topic, "sent", n); }

void BusStats::RecordReceived(std::string_view topic, uint64_t n) {
  Add(messages_, topic, "received", n);
}

void BusStats::RecordPublishTimeout(std::string_view topic) {
  Add(messages_, topic, "timeout", 1);
}

uint64_t BusStats::dropped(std::string_view topic, std::string_view reason) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = dropped_.find(Key(std::string(topic), std::string(reason)));
  return it == dropped_.end() ? 0 : it->second;
}

uint64_t BusStats::received(std::string_view topic) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = messages_.find(Key(std::string(topic), "received"));
  return it == messages_.end() ? 0 : it->second;
}

std::map<BusStats::Key, uint64_t> BusStats::Dropped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return dropped_;
}

std::map<BusStats::Key, uint64_t> BusStats::Messages() const {
  std::lock_guard<std::mutex> lock(mu_);
  return messages_;
}

void BusStats::RecordEndpoint(std::string_view topic, std::string_view kind, int delta) {
  std::lock_guard<std::mutex> lock(mu_);
  endpoints_[Key(std::string(topic), std::string(kind))] += delta;
}

std::map<BusStats::Key, uint64_t> BusStats::Endpoints() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::map<Key, uint64_t> live;
  for (const auto& [key, count] : endpoints_) live[key] = static_cast<uint64_t>(std::max<int64_t>(0, count));
  return live;
}

}  // namespace pse::bus
