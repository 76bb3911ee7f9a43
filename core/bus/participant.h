// A process's membership in one DDS domain and one run: the DDS participant,
// the publisher and subscriber bound to the run's partition, and the bus stats.
//
// Every pse topic lives in the DDS partition named after the run id, so two
// experiments on one domain never see each other's samples. Without
// CYCLONEDDS_URI in the environment the domain uses the repository's
// loopback-only Cyclone configuration (deploy/cyclonedds/loopback.xml, compiled
// in), so nothing leaves the machine unless the user asks for it. With
// BusOptions::security the participant authenticates, is access-controlled and
// encrypts through Cyclone's DDS Security plugins (docs/operations.md, "Security").
// Construction throws pse::Error; the object is thread-safe and must outlive
// the endpoints created from it.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/bus/bus_stats.h"
#include "core/security/material.h"

namespace pse::proto {
class ExperimentConfig;
}

namespace pse::bus {

struct BusOptions {
  uint32_t domain_id = 0;
  std::string run_id = "local";   // DDS partition and envelope run id.
  uint32_t stream_max_samples = 256;  // Queue bound of stream readers and writers.
  std::chrono::milliseconds max_blocking{10000};  // How long a full stream blocks a writer.
  // DDS Security: on when set. The files are checked when the participant is
  // created; a bad one throws pse::Error naming it.
  std::optional<security::SecurityFiles> security;
  // Off only in tests that act as a stranger's DDS stack would, presenting an
  // expired or revoked identity to the peers, which must refuse it themselves.
  bool check_security_files = true;
};

// Bus options of a run, taken from its validated config. `role` is the
// identity the process takes when bus.security is on and names none.
BusOptions BusOptionsFromConfig(const proto::ExperimentConfig& config, const std::string& role);

class Participant {
 public:
  explicit Participant(BusOptions options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const BusOptions& options() const { return options_; }
  BusStats& stats() { return *stats_; }
  std::shared_ptr<BusStats> shared_stats() const { return stats_; }

  // DDS entity handles (dds_entity_t), for the endpoints in this folder only.
  int32_t dds_participant() const { return participant_; }
  int32_t dds_publisher() const { return publisher_; }
  int32_t dds_subscriber() const { return subscriber_; }

 private:
  BusOptions options_;
  std::shared_ptr<BusStats> stats_;
  int32_t participant_ = 0;
  int32_t publisher_ = 0;
  int32_t subscriber_ = 0;
};

}  // namespace pse::bus
