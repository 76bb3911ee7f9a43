// `pse`: the one command of the project. `pse --help` lists the subcommands;
// `pse SUBCOMMAND --help` explains one.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/logging.h"
#include "core/memory.h"
#include "tools/commands.h"

namespace {

struct Command {
  const char* group;
  const char* name;
  const char* summary;
  int (*run)(const pse::tools::Args&);
};

const Command kCommands[] = {
    {"config", "check", "validate a config file and print it with every default", pse::tools::ConfigCheck},
    {"bench", "bus", "trajectory throughput over the bus vs raw DDS, two processes", pse::tools::BenchBus},
};

void PrintHelp() {
  std::printf("usage: pse COMMAND [SUBCOMMAND] [flags]   (pse COMMAND SUBCOMMAND --help for details)\n\n");
  std::printf("PSE multi-robot training service: Partial Symmetry Exploitation over DDS.\n\ncommands:\n");
  for (const Command& c : kCommands) {
    std::string name = std::string(c.group) + " " + c.name;
    std::printf("  %-18s %s\n", name.c_str(), c.summary);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  pse::InitLogging("pse", "-");
  pse::TuneAllocatorForLargeMessages();
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    PrintHelp();
    return args.empty() ? 2 : 0;
  }
  for (const Command& c : kCommands) {
    if (args[0] != c.group) continue;
    if (args.size() < 2 || args[1] != c.name) continue;
    try {
      return c.run(pse::tools::Args(args.begin() + 2, args.end()));
    } catch (const pse::Error& e) {
      std::fprintf(stderr, "pse %s %s: %s\n", c.group, c.name, e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pse %s %s: unexpected error: %s\n", c.group, c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "pse: unknown command '%s%s%s' (see pse --help)\n", args[0].c_str(),
               args.size() > 1 ? " " : "", args.size() > 1 ? args[1].c_str() : "");
  return 2;
}
