// pse config check FILE: validates a config and prints the effective config.
#include <cstdio>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "tools/commands.h"

namespace pse::tools {

int ConfigCheck(const Args& args) {
  Flags flags("pse config check FILE",
              "Parses FILE (protobuf text format, proto/config.proto), validates every value\n"
              "and prints the effective configuration with all defaults filled in. Exits 1\n"
              "with FILE:LINE and the field name on the first error.");
  flags.Bool("quiet", "print nothing on success");
  if (!flags.Parse(args)) return 0;
  if (flags.positional().size() != 1) throw Error("expects exactly one FILE (see --help)");
  const std::string& path = flags.positional()[0];
  const proto::ExperimentConfig config = config::LoadConfig(path);
  if (!flags.GetBool("quiet")) {
    std::printf("# %s: valid\n%s", path.c_str(), config::EffectiveConfigText(config).c_str());
  }
  return 0;
}

}  // namespace pse::tools
