#include "core/bus/participant_security.h"

#include <filesystem>

#include "core/error.h"

namespace pse::bus {
namespace {

std::string Identity(const std::optional<security::SecurityFiles>& security) {
  return security ? security->identity_certificate + "|" + security->permissions : "";
}

std::string Describe(const std::string& identity) {
  return identity.empty() ? std::string("no DDS Security") : "identity " + identity.substr(0, identity.find('|'));
}

}  // namespace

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
  // Cyclone's own extension: peers whose certificate the CA's list revokes fail the handshake.
  if (!files.revocation_list.empty()) {
    dds_qset_prop(qos, "org.eclipse.cyclonedds.sec.auth.crl", uri(files.revocation_list).c_str());
  }
}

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

void DomainIdentities::Check(uint32_t domain_id, const std::optional<security::SecurityFiles>& security) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = identity_of_domain_.find(domain_id);
  const std::string identity = Identity(security);
  if (it == identity_of_domain_.end() || it->second == identity) return;
  throw Error("bus: this process already joined DDS domain " + std::to_string(domain_id) + " with " +
              Describe(it->second) + "; Cyclone cannot give a second participant " + Describe(identity) +
              " in the same process (one identity per process)");
}

void DomainIdentities::Claim(uint32_t domain_id, const std::optional<security::SecurityFiles>& security) {
  std::lock_guard<std::mutex> lock(mu_);
  identity_of_domain_.emplace(domain_id, Identity(security));
}

DomainIdentities& ProcessDomainIdentities() {
  static DomainIdentities identities;
  return identities;
}

}  // namespace pse::bus
