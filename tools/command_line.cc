#include "tools/command_line.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/logging.h"
#include "core/memory.h"
#include "core/process.h"

namespace pse::tools {
namespace {

constexpr char kTorchHalf[] = "pse-torch";

void PrintHelp(const std::vector<Command>& commands) {
  std::printf("usage: pse COMMAND [SUBCOMMAND] [flags]   (pse COMMAND SUBCOMMAND --help for details)\n\n");
  std::printf("PSE multi-robot training service: Partial Symmetry Exploitation over DDS.\n\ncommands:\n");
  for (const Command& c : commands) {
    const std::string name = std::string(c.group) + (c.name[0] ? " " : "") + c.name;
    std::printf("  %-18s %s\n", name.c_str(), c.summary);
  }
}

// Replaces this process with pse-torch (same pid, so whoever started `pse`
// still waits on and signals the command); returns only on failure.
int ExecTorchHalf(const std::string& display, int argc, char** argv) {
  std::string path;
  try {
    path = (std::filesystem::path(SelfExecutable()).parent_path() / kTorchHalf).string();
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: cannot find %s: %s\n", display.c_str(), kTorchHalf, e.what());
    return 1;
  }
  std::vector<char*> args = {const_cast<char*>(path.c_str())};
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execv(path.c_str(), args.data());
  std::fprintf(stderr, "%s: cannot start %s (%s), which runs the LibTorch commands; build it with `make build`\n",
               display.c_str(), path.c_str(), std::strerror(errno));
  return 1;
}

}  // namespace

int CommandMain(const std::vector<Command>& commands, const char* program, int argc, char** argv, const char* help) {
  const Args args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    if (help != nullptr) {
      std::printf("%s\n", help);
    } else {
      PrintHelp(commands);
    }
    return args.empty() ? 2 : 0;
  }
  for (const Command& c : commands) {
    if (args[0] != c.group) continue;
    const bool has_sub = c.name[0] != '\0';
    if (has_sub && (args.size() < 2 || args[1] != c.name)) continue;
    const std::string display = std::string("pse ") + c.group + (has_sub ? " " : "") + c.name;
    if (c.run == nullptr) return ExecTorchHalf(display, argc, argv);
    InitLogging("pse", "-");
    TuneAllocatorForLargeMessages();
    try {
      return c.run(Args(args.begin() + (has_sub ? 2 : 1), args.end()));
    } catch (const Error& e) {
      std::fprintf(stderr, "%s: %s\n", display.c_str(), e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: unexpected error: %s\n", display.c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "%s: unknown command '%s%s%s' (see pse --help)\n", program, args[0].c_str(),
               args.size() > 1 ? " " : "", args.size() > 1 ? args[1].c_str() : "");
  return 2;
}

}  // namespace pse::tools
