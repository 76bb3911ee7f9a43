// pse security init --out DIR --run RUN: the DDS Security material of a run
// (CA, identities, governance, per-role permissions for the run's partition),
// laid out as core/security/material.h describes; --rotate issues new
// identities under the same CA, --revoke-replaced revokes the ones rotations
// replaced.
#include <cstdio>
#include <filesystem>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "core/security/material.h"
#include "tools/commands.h"

namespace pse::tools {

int SecurityInit(const Args& args) {
  Flags flags("pse security init --out DIR --run RUN [--roles replay,learner,…] [--days N] [--rotate | --revoke-replaced]",
              "Makes a CA (DIR/ca.pem, DIR/ca.key), the governance document (discovery,\n"
              "liveliness and every pse_* topic encrypted and access-controlled) and, per\n"
              "role, an identity certificate, its key and a least-privilege permissions\n"
              "document for the run's DDS partition, all signed by the CA. An existing CA in\n"
              "DIR is reused, so roles can be added later. Turn it on with\n"
              "bus { security { directory: \"DIR\" } } or PSE_SECURITY_DIR=DIR.\n"
              "Roles: replay, quantifier, learner, actor, robot, observer (default: all).\n"
              "--rotate: new identities for the roles in DIR under the same CA, the old ones kept in\n"
              "DIR/<role>/replaced/; running services go on and take theirs at their next restart.\n"
              "--revoke-replaced (once every service restarted): DIR/crl.pem revokes every replaced\n"
              "certificate; peers that start after it refuse a participant presenting one.");
  flags.String("out", "", "output folder (required)")
      .String("run", "", "the run id the grants are for: its DDS partition ('*': any run; default: --config's run_id)")
      .String("config", "", "experiment config whose run_id the grants are for")
      .String("roles", "", "comma-separated roles (default: every role; with --rotate every role in DIR)")
      .Int("days", 365, "validity of the certificates, permissions and revocation list, in days")
      .Bool("rotate", "new identities under DIR's CA for the roles present")
      .Bool("revoke-replaced", "write DIR/crl.pem revoking every certificate a rotation replaced")
      .Bool("if-absent", "do nothing if DIR already holds material (an init step that runs at every start)");
  if (!flags.Parse(args)) return 0;
  const std::string out = flags.GetString("out");
  if (out.empty()) throw Error("--out is required (see --help)");
  const int64_t days = flags.GetInt("days");
  if (days < 1 || days > 36500) throw Error("--days must be 1–36500, not " + std::to_string(days));
  const security::Validity validity = security::ValidForDays(static_cast<int>(days));
  if (flags.GetBool("rotate") && flags.GetBool("revoke-replaced")) {
    throw Error("--rotate and --revoke-replaced are two steps: rotate, restart every service, then revoke");
  }
  if (flags.GetBool("revoke-replaced")) {
    const int revoked = security::WriteRevocationList(out, validity);
    std::printf("wrote %s/crl.pem: %d replaced certificate%s revoked, valid %lld days (make it again before)\n",
                out.c_str(), revoked, revoked == 1 ? "" : "s", static_cast<long long>(days));
    return 0;
  }
  if (flags.GetBool("if-absent") && std::filesystem::exists(out + "/governance.p7s")) {
    std::printf("%s already holds DDS Security material; left as it is\n", out.c_str());
    return 0;
  }
  security::MaterialOptions options;
  options.out_dir = out;
  options.partition = flags.GetString("run");
  if (options.partition.empty() && !flags.GetString("config").empty()) {
    options.partition = config::LoadConfig(flags.GetString("config")).run_id();
  }
  if (options.partition.empty()) {
    throw Error("--run is required: the grants name the run's DDS partition (--run '*' grants every run)");
  }
  options.roles = ListFlagItems(flags.GetString("roles"));
  options.validity = validity;
  options.rotate = flags.GetBool("rotate");
  for (const std::string& file : security::WriteSecurityMaterial(options)) std::printf("wrote %s\n", file.c_str());
  if (options.rotate) {
    std::printf("new identities issued; running services keep theirs and take the new ones at their next restart.\n"
                "once every service has restarted: pse security init --out %s --revoke-replaced\n",
                out.c_str());
  }
  std::printf("keep %s/ca.key off the cluster: it can mint identities\n", out.c_str());
  return 0;
}

}  // namespace pse::tools
