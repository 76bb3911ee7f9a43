// Counters of one process's bus traffic: samples sent and received per topic,
// and samples dropped per (topic, reason).
//
// Thread-safe. Drops are rare, so they sit behind a mutex; the first drop of
// each (topic, reason) is logged as a warning, later ones are only counted.
// core/metrics maps a snapshot of these counters to Prometheus.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

namespace pse::bus {

// Why a sample that arrived on a topic was not delivered.
namespace drop_reason {
inline constexpr std::string_view kParseError = "parse_error";  // Payload is not the protobuf type.
inline constexpr std::string_view kWrongType = "wrong_type";    // Envelope names another type.
inline constexpr std::string_view kForeignRun = "foreign_run";  // Envelope names another run id.
}  // namespace drop_reason

class BusStats {
 public:
  using Key = std::pair<std::string, std::string>;  // (topic, reason or direction)

  void RecordDrop(std::string_view topic, std::string_view reason, std::string_view detail);
  void RecordSent(std::string_view topic, uint64_t n = 1);
  void RecordReceived(std::string_view topic, uint64_t n = 1);
  void RecordPublishTimeout(std::string_view topic);
  // A DDS reader or writer of this process made (+1) or deleted (−1).
  void RecordEndpoint(std::string_view topic, std::string_view kind, int delta);

  uint64_t dropped(std::string_view topic, std::string_view reason) const;
  uint64_t received(std::string_view topic) const;

  // Copies of all counters, for exporting.
  std::map<Key, uint64_t> Dropped() const;
  std::map<Key, uint64_t> Messages() const;  // (topic, "sent"|"received"|"timeout")
  std::map<Key, uint64_t> Endpoints() const;  // (topic, "reader"|"writer"): live now.

 private:
  void Add(std::map<Key, uint64_t>& counters, std::string_view topic, std::string_view what,
           uint64_t n);

  mutable std::mutex mu_;
  std::map<Key, uint64_t> dropped_;
  std::map<Key, uint64_t> messages_;
  std::map<Key, int64_t> endpoints_;
};

}  // namespace pse::bus
