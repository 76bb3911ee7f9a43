#include "core/bus/participant.h"

#include <dds/dds.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <mutex>
#include <set>

#include "core/bus/loopback_config.h"
#include "core/bus/participant_security.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/security/x509.h"
#include "proto/config.pb.h"

namespace pse::bus {
namespace {

bool UserGaveCycloneConfig() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  return uri != nullptr && uri[0] != '\0';
}

// DDS domains are process-wide in Cyclone: create each one once, with the
// loopback configuration, before the first participant joins it.
void EnsureLoopbackDomain(uint32_t domain_id) {
  static std::mutex mu;
  static std::set<uint32_t> created;
  std::lock_guard<std::mutex> lock(mu);
  if (created.count(domain_id) != 0) return;
  const dds_entity_t domain = dds_create_domain(domain_id, kLoopbackCycloneConfig);
  if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) {
    throw Error("bus: cannot create DDS domain " + std::to_string(domain_id) +
                " with the loopback configuration: " + dds_strretcode(domain));
  }
  created.insert(domain_id);
}

dds_entity_t Check(dds_entity_t entity, const char* what) {
  if (entity < 0) throw Error(std::string("bus: cannot create ") + what + ": " + dds_strretcode(entity));
  return entity;
}

}  // namespace

BusOptions BusOptionsFromConfig(const proto::ExperimentConfig& config, const std::string& role) {
  BusOptions options;
  options.domain_id = config.bus().dds_domain();
  options.run_id = config.run_id();
  options.stream_max_samples = config.bus().stream_max_samples();
  options.max_blocking = std::chrono::milliseconds(config.bus().max_blocking_ms());
  if (config.bus().has_security()) options.security = SecurityFilesFromConfig(config.bus().security(), role);
  return options;
}

Participant::Participant(BusOptions options)
    : options_(std::move(options)), stats_(std::make_shared<BusStats>()) {
  if (options_.domain_id > 230) {
    throw Error("bus: DDS domain id " + std::to_string(options_.domain_id) + " is above 230");
  }
  if (!UserGaveCycloneConfig()) EnsureLoopbackDomain(options_.domain_id);
  ProcessDomainIdentities().Check(options_.domain_id, options_.security);
  if (options_.security && options_.check_security_files) security::CheckSecurityFiles(*options_.security);  // Throws naming the file.
  dds_qos_t* participant_qos = dds_create_qos();
  if (options_.security) SetSecurityProperties(participant_qos, *options_.security);
  participant_ = dds_create_participant(options_.domain_id, participant_qos, nullptr);
  dds_delete_qos(participant_qos);
  if (participant_ < 0 && options_.security) {
    throw Error(std::string("bus: DDS Security refused the participant (") + dds_strretcode(participant_) + "): " +
                (options_.check_security_files ? "its files passed pse's checks, so see"
                                               : "pse's own checks of its files were skipped; see") +
                " Cyclone's log (CYCLONEDDS_URI with Tracing) for the plugin's reason, e.g. a permissions document "
                "whose subject is not the certificate's");
  }
  Check(participant_, "DDS participant");
  ProcessDomainIdentities().Claim(options_.domain_id, options_.security);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_partition1(qos, options_.run_id.c_str());
  publisher_ = dds_create_publisher(participant_, qos, nullptr);
  subscriber_ = dds_create_subscriber(participant_, qos, nullptr);
  dds_delete_qos(qos);
  if (publisher_ < 0 || subscriber_ < 0) {
    dds_delete(participant_);
    throw Error("bus: cannot create the DDS publisher/subscriber for partition '" +
                options_.run_id + "'");
  }
  if (options_.security) {  // Which identity, so that an operator sees a rotation taken up.
    const std::string certificate = ReadWholeFile(options_.security->identity_certificate).value_or("");
    spdlog::info("bus: joined DDS domain {} partition '{}' with DDS Security as {} (certificate serial {}){}",
                 options_.domain_id, options_.run_id, security::SubjectOf(certificate), security::SerialOf(certificate),
                 options_.security->revocation_list.empty() ? "" : ", checking peers against " + options_.security->revocation_list);
  } else {
    spdlog::debug("bus: joined DDS domain {} partition '{}'", options_.domain_id, options_.run_id);
  }
}

Participant::~Participant() { dds_delete(participant_); }

}  // namespace pse::bus
