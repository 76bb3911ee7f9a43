#include "core/security/roles.h"

#include "core/error.h"

namespace pse::security {

const std::vector<RoleGrant>& DefaultRoles() {
  // The quantifier reads trajectories too: it samples their saved sim states.
  static const std::vector<RoleGrant> roles = {
      {"replay", {"pse_sample_batches", "pse_actor_credit"}, {"pse_trajectories", "pse_sample_requests", "pse_credit_requests"}},
      {"quantifier", {"pse_symmetry"}, {"pse_trajectories", "pse_weights"}},
      {"learner", {"pse_weights", "pse_sample_requests"}, {"pse_sample_batches", "pse_symmetry"}},
      {"actor", {"pse_trajectories", "pse_credit_requests"}, {"pse_weights", "pse_actor_credit"}},
      {"robot", {}, {"pse_weights", "pse_symmetry"}},
      {"observer", {}, {"pse_weights", "pse_symmetry"}},
  };
  return roles;
}

const RoleGrant& FindRole(const std::vector<RoleGrant>& grants, const std::string& role) {
  std::string known;
  for (const RoleGrant& grant : grants) {
    if (grant.role == role) return grant;
    known += (known.empty() ? "" : ", ") + grant.role;
  }
  throw Error("security: unknown role '" + role + "' (roles: " + known + ")");
}

std::string SubjectForRole(const std::string& role) { return "CN=pse-" + role + ",O=pse"; }

}  // namespace pse::security
