// What `pse` and `pse-torch` share: a table of subcommands and the main()
// that finds one and runs it. `pse` is the light half (no LibTorch: `pse up`,
// `pse status`, `pse experiment` start in milliseconds); the commands that
// train or run a network live in `pse-torch`, which `pse` execs in its place,
// so users only ever type `pse`.
#pragma once

#include <vector>

#include "tools/commands.h"

namespace pse::tools {

struct Command {
  const char* group;    // "bench"
  const char* name;     // "sim", or "" for a command without a subcommand
  const char* summary;  // one line for --help
  // The command, or nullptr where it lives in pse-torch: `pse` then execs
  // pse-torch (beside it) with the same arguments.
  int (*run)(const Args&);
};

// The whole of main() for a command table: help, dispatch, and errors turned
// into "pse GROUP NAME: message" with exit code 1 (2 for an unknown command).
// `program` names the binary in its own messages ("pse", "pse-torch");
// `help`, where set, is printed for --help instead of the table's listing.
int CommandMain(const std::vector<Command>& commands, const char* program, int argc, char** argv,
                const char* help = nullptr);

}  // namespace pse::tools
