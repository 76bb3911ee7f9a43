#include "core/bus/participant.h"

#include <dds/dds.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

#include "core/bus/loopback_config.h"
#include "core/error.h"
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

// Cyclone 0.10 gives every participant of a domain in one process the
// security settings of the first (its plugins are per domain), so a second
// identity would silently act with the first one's grants. Refuse it instead.
class DomainIdentities {
 public:
  // Throws if the process joined `domain_id` with another identity.
  void Check(uint32_t domain_id, const std::optional<security::SecurityFiles>& security) {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = identity_of_domain_.find(domain_id);
    const std::string identity = Identity(security);
    if (it == identity_of_domain_.end() || it->second == identity) return;
    throw Error("bus: this process already joined DDS domain " + std::to_string(domain_id) + " with " +
                Describe(it->second) + "; Cyclone cannot give a second participant " + Describe(identity) +
                " in the same process (one identity per process)");
  }
  // Records the identity of a participant that was created.
  void Claim(uint32_t domain_id, const std::optional<security::SecurityFiles>& security) {
    std::lock_guard<std::mutex> lock(mu_);
    identity_of_domain_.emplace(domain_id, Identity(security));
  }

 private:
  static std::string Identity(const std::optional<security::SecurityFiles>& security) {
    return security ? security->identity_certificate + "|" + security->permissions : "";
  }
  static std::string Describe(const std::string& identity) {
    return identity.empty() ? std::string("no DDS Security") : "identity " + identity.substr(0, identity.find('|'));
  }
  std::mutex mu_;
  std::map<uint32_t, std::string> identity_of_domain_;
};

DomainIdentities& ProcessDomainIdentities() {
  static DomainIdentities identities;
  return identities;
}

dds_entity_t Check(dds_entity_t entity, const char* what) {
  if (entity < 0) throw Error(std::string("bus: cannot create ") + what + ": " + dds_strretcode(entity));
  return entity;
}

// Cyclone takes the plugins by library path and the files as file: URIs.
void SetSecurityProperties(dds_qos_t* qos, const security::SecurityFiles& files) {
  const std::string plugins = PSE_DDS_SECURITY_DIR;
  const auto uri = [](const std::string& path) {
    return "file:" + std::filesystem::absolute(path).lexically_normal().string();
  };
  dds_qset_prop(qos, "dds.sec.auth.library.path", (plugins + "/libdds_security_auth.so").c_str());
  dds_qset_prop(qos, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(qos, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(qos, "dds.sec.crypto.library.path", (plugins + "/libdds_security_crypto.so").c_str());
  dds_qset_prop(qos, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(qos, "dds.sec.access.library.path", (plugins + "/libdds_security_ac.so").c_str());
  dds_qset_prop(qos, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(qos, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", uri(files.identity_ca).c_str());
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", uri(files.identity_certificate).c_str());
  dds_qset_prop(qos, "dds.sec.auth.private_key", uri(files.private_key).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", uri(files.permissions_ca).c_str());
  dds_qset_prop(qos, "dds.sec.access.governance", uri(files.governance).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions", uri(files.permissions).c_str());
}

// The config's files: the directory's layout for the role, each replaced by
// an explicitly given path.
security::SecurityFiles SecurityFilesFromConfig(const proto::BusSecurityConfig& config,
                                                const std::string& default_role) {
  const std::string role = config.role().empty() ? default_role : config.role();
  security::SecurityFiles files = security::FilesForRole(config.directory(), role);
  const auto replace = [](std::string& file, const std::string& given) {
    if (!given.empty()) file = given;
  };
  replace(files.identity_ca, config.identity_ca());
  replace(files.permissions_ca, config.permissions_ca());
  replace(files.governance, config.governance());
  replace(files.identity_certificate, config.identity_certificate());
  replace(files.private_key, config.private_key());
  replace(files.permissions, config.permissions());
  return files;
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
  if (options_.security) security::CheckSecurityFiles(*options_.security);  // Throws naming the file.
  dds_qos_t* participant_qos = dds_create_qos();
  if (options_.security) SetSecurityProperties(participant_qos, *options_.security);
  participant_ = dds_create_participant(options_.domain_id, participant_qos, nullptr);
  dds_delete_qos(participant_qos);
  if (participant_ < 0 && options_.security) {
    throw Error(std::string("bus: DDS Security refused the participant (") + dds_strretcode(participant_) +
                "): its files passed pse's checks, so see Cyclone's log (CYCLONEDDS_URI with Tracing) for "
                "the plugin's reason, e.g. a permissions document whose subject is not the certificate's");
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
  spdlog::debug("bus: joined DDS domain {} partition '{}'{}", options_.domain_id, options_.run_id,
                options_.security ? " with DDS Security" : "");
}

Participant::~Participant() { dds_delete(participant_); }

}  // namespace pse::bus
