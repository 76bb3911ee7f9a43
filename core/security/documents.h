// The two XML documents of DDS Security's access control (OMG DDS Security
// 1.1, §9.4), unsigned; material.cc signs them.
#pragma once

#include <string>

#include "core/security/roles.h"
#include "core/security/x509.h"

namespace pse::security {

// One domain rule for domains 0–230: only authenticated participants join,
// discovery and liveliness are encrypted, and every pse_* topic has read and
// write access control with encrypted (AES-GCM: authenticated) metadata and data.
std::string GovernanceXml();

// The grant of `grant.role` for the certificate subject `subject`, valid over
// `validity`, in DDS partition `partition` only (a run's id: runs are
// partitions; "*" any run); everything not allowed is denied.
std::string PermissionsXml(const RoleGrant& grant, const std::string& subject, const Validity& validity,
                           const std::string& partition);

}  // namespace pse::security
