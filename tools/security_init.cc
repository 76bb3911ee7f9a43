// pse security init --out DIR: the DDS Security material of a run (CA,
// identities, governance, per-role permissions), laid out as
// core/security/material.h describes.
#include <cstdio>

#include "core/error.h"
#include "core/flags.h"
#include "core/security/material.h"
#include "tools/commands.h"

namespace pse::tools {

int SecurityInit(const Args& args) {
  Flags flags("pse security init --out DIR [--roles replay,learner,…] [--days N]",
              "Makes a CA (DIR/ca.pem, DIR/ca.key), the governance document (discovery,\n"
              "liveliness and every pse_* topic encrypted and access-controlled) and, per\n"
              "role, an identity certificate, its key and a least-privilege permissions\n"
              "document, all signed by the CA. An existing CA in DIR is reused, so roles\n"
              "can be added later. Turn it on with bus { security { directory: \"DIR\" } }.\n"
              "Roles: replay, quantifier, learner, actor, robot, observer (default: all).");
  flags.String("out", "", "output folder (required)")
      .String("roles", "", "comma-separated roles (default: every role)")
      .Int("days", 365, "validity of the certificates and permissions, in days");
  if (!flags.Parse(args)) return 0;
  security::MaterialOptions options;
  options.out_dir = flags.GetString("out");
  if (options.out_dir.empty()) throw Error("--out is required (see --help)");
  const int64_t days = flags.GetInt("days");
  if (days < 1 || days > 36500) throw Error("--days must be 1–36500, not " + std::to_string(days));
  options.roles = ListFlagItems(flags.GetString("roles"));
  options.validity = security::ValidForDays(static_cast<int>(days));
  for (const std::string& file : security::WriteSecurityMaterial(options)) std::printf("wrote %s\n", file.c_str());
  std::printf("keep %s/ca.key off the cluster: it can mint identities\n", options.out_dir.c_str());
  return 0;
}

}  // namespace pse::tools
