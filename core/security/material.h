// The DDS Security material of a run, as `pse security init --out DIR` writes it:
//
//   DIR/ca.pem              the CA: identity CA and permissions CA of the run
//   DIR/ca.key              its private key (0600): keep it off the cluster
//   DIR/governance.p7s      the governance document, signed by the CA
//   DIR/<role>/identity.pem the role's certificate, subject CN=pse-<role>,O=pse
//   DIR/<role>/identity.key its private key (0600)
//   DIR/<role>/permissions.p7s  the role's grant (roles.h), signed by the CA
//
// A service of role R reads DIR/ca.pem, DIR/governance.p7s and DIR/R/*: one
// Kubernetes Secret per role holds exactly that.
#pragma once

#include <string>
#include <vector>

#include "core/security/roles.h"
#include "core/security/x509.h"

namespace pse::security {

// The six files one participant needs.
struct SecurityFiles {
  std::string identity_ca;
  std::string permissions_ca;
  std::string governance;
  std::string identity_certificate;
  std::string private_key;
  std::string permissions;
};

SecurityFiles FilesForRole(const std::string& dir, const std::string& role);

struct MaterialOptions {
  std::string out_dir;
  std::vector<std::string> roles;                 // Empty: every grant's role.
  std::vector<RoleGrant> grants = DefaultRoles();
  Validity validity;                              // Certificates and permissions.
  std::string ca_subject = "CN=pse CA,O=pse";
};

// Validity from an hour ago (clock skew between machines) to `days` from now.
Validity ValidForDays(int days);

// Writes the layout above; an existing CA in out_dir is reused, so roles can
// be added later. Throws pse::Error naming the file on failure. Returns the
// files written, for the user.
std::vector<std::string> WriteSecurityMaterial(const MaterialOptions& options);

// Reads and checks the six files: each exists and is readable, the identity
// certificate is valid now and chains to the identity CA, the key is its key,
// and both documents verify against the permissions CA. Throws pse::Error
// naming the file and the cause, so that a misconfigured participant fails at
// start with a message instead of DDS's bare "error".
void CheckSecurityFiles(const SecurityFiles& files);

}  // namespace pse::security
