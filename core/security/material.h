// The DDS Security material of a run, as `pse security init --out DIR` writes it:
//
//   DIR/ca.pem              the CA: identity CA and permissions CA of the run
//   DIR/ca.key              its private key (0600): keep it off the cluster
//   DIR/governance.p7s      the governance document, signed by the CA
//   DIR/<role>/identity.pem the role's certificate, subject CN=pse-<role>,O=pse
//   DIR/<role>/identity.key its private key (0600)
//   DIR/<role>/permissions.p7s  the role's grant (roles.h), signed by the CA
//   DIR/<role>/replaced/<serial>.pem  certificates a rotation replaced
//   DIR/crl.pem             the CA's revocation list, once replaced ones are revoked
//
// Each role folder also holds copies of ca.pem, governance.p7s and crl.pem,
// so DIR/R/ alone is all a service of role R needs (one bind mount in compose,
// one Kubernetes Secret); FilesForRole takes the role folder's copies first.
//
// Rotation: WriteSecurityMaterial with `rotate` issues every role present a
// new identity under the same CA, keeping the old certificate in replaced/;
// running services keep theirs (still valid) and take the new one at their
// next restart, so no cluster-wide restart is needed. Once every service has
// restarted, WriteRevocationList revokes the replaced ones: a participant that
// presents one is refused by every peer that started after.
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
  std::string revocation_list;  // "" if the run has none.
};

SecurityFiles FilesForRole(const std::string& dir, const std::string& role);

struct MaterialOptions {
  std::string out_dir;
  std::vector<std::string> roles;                 // Empty: every grant's role.
  std::vector<RoleGrant> grants = DefaultRoles();
  Validity validity;                              // Certificates and permissions.
  std::string ca_subject = "CN=pse CA,O=pse";
  std::string partition;  // The run id the grants are for ("*": any run); required.
  bool rotate = false;    // Needs the CA in out_dir; roles default to those present.
};

// Validity from an hour ago (clock skew between machines) to `days` from now.
Validity ValidForDays(int days);

// Writes the layout above; an existing CA in out_dir is reused, so roles can
// be added later, and a role's existing certificate is kept in replaced/.
// Throws pse::Error naming the file on failure. Returns the files written.
std::vector<std::string> WriteSecurityMaterial(const MaterialOptions& options);

// Writes DIR/crl.pem, signed by DIR's CA, revoking every certificate in
// DIR/*/replaced/, valid over `validity` (after it peers refuse everyone:
// make it again before). Returns how many it revokes.
int WriteRevocationList(const std::string& dir, const Validity& validity);

// Reads and checks the files: each exists and is readable, the identity
// certificate is valid now, chains to the identity CA and is not revoked by
// the revocation list (if any, itself signed by the CA), the key is its key,
// and both documents verify against the permissions CA. Throws pse::Error
// naming the file and the cause, so that a misconfigured participant fails at
// start with a message instead of DDS's bare "error".
void CheckSecurityFiles(const SecurityFiles& files);

}  // namespace pse::security
