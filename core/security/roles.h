// Who may do what on the bus: one grant per role, least privilege
// (DESIGN.md §2 lists the topics). A role's identity certificate has the
// subject "CN=pse-<role>,O=pse" and its permissions document allows exactly
// the topics below, in every partition (runs are partitions), on every domain.
#pragma once

#include <string>
#include <vector>

namespace pse::security {

struct RoleGrant {
  std::string role;
  std::vector<std::string> publish;    // Topic names (fnmatch patterns allowed).
  std::vector<std::string> subscribe;
};

// replay, quantifier, learner, actor, robot, observer.
const std::vector<RoleGrant>& DefaultRoles();

// The grant named `role` among `grants`; throws pse::Error listing the roles if none.
const RoleGrant& FindRole(const std::vector<RoleGrant>& grants, const std::string& role);

// "CN=pse-<role>,O=pse".
std::string SubjectForRole(const std::string& role);

}  // namespace pse::security
