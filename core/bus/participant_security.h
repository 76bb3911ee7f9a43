// How a participant joins with DDS Security (core/bus internal): the
// config's files, Cyclone's security properties, and the one-identity-per-
// process rule of Cyclone 0.10.
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "core/security/material.h"
#include "proto/config.pb.h"

namespace pse::bus {

// The config's files: the directory's layout for the role (the config's, else
// `default_role`), each replaced by an explicitly given path.
security::SecurityFiles SecurityFilesFromConfig(const proto::BusSecurityConfig& config, const std::string& default_role);

// Cyclone takes the plugins by library path and the files as file: URIs.
void SetSecurityProperties(dds_qos_t* qos, const security::SecurityFiles& files);

// Cyclone 0.10 gives every participant of a domain in one process the
// security settings of the first (its plugins are per domain), so a second
// identity would silently act with the first one's grants. Refuse it instead.
class DomainIdentities {
 public:
  // Throws pse::Error if the process joined `domain_id` with another identity.
  void Check(uint32_t domain_id, const std::optional<security::SecurityFiles>& security);
  // Records the identity of a participant that was created.
  void Claim(uint32_t domain_id, const std::optional<security::SecurityFiles>& security);

 private:
  std::mutex mu_;
  std::map<uint32_t, std::string> identity_of_domain_;  // "" = no DDS Security.
};

// The process's one instance.
DomainIdentities& ProcessDomainIdentities();

}  // namespace pse::bus
