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
    {"bench", "sim", "environment steps/s vs raw Bullet stepping, per task and level", pse::tools::BenchSim},
    {"bench", "inference", "actor forward: Eigen path vs LibTorch, batch 1/8/32", pse::tools::BenchInference},
    {"bench", "learner", "update samples/s and the pse/baseline cost ratio (MAPPO, QMIX, MADDPG)", pse::tools::BenchLearner},
    {"bench", "learners", "MAPPO iterations/s: one learner vs two data-parallel ranks over c10d Gloo", pse::tools::BenchLearners},
    {"bench", "replay", "off-policy replay table insert/sample rate vs a plain in-process copy", pse::tools::BenchReplay},
    {"bench", "train", "pse train's env steps/s and its time split: env, inference, update", pse::tools::BenchTrain},
    {"bench", "pipeline", "time to a return, trained steps/s and dropped share: pse up vs pse train", pse::tools::BenchPipeline},
    {"quantify", "", "symmetry degree D of a task at a level (paired rollouts)", pse::tools::Quantify},
    {"render", "", "top-down PNG of an episode's trajectories", pse::tools::Render},
    {"train", "", "single-process MAPPO training (baseline, se, pse)", pse::tools::Train},
    {"experiment", "", "grid of train runs over variants × levels × seeds, with plots", pse::tools::Experiment},
    {"up", "", "the local training cluster: replay, quantifier, learner, N actors", pse::tools::Up},
    {"status", "", "a run's newest weights version and symmetry estimate", pse::tools::Status},
    {"pull-weights", "", "the newest weights of a run to a file (and an ONNX or TorchScript export)", pse::tools::PullWeights},
    {"export", "", "a weights file's actor as an ONNX model or a TorchScript module", pse::tools::Export},
    {"mocap", "", "the motion-capture stand-in: a real-time world publishing ROS 2 poses, taking Twists", pse::tools::Mocap},
    {"robots", "", "the robot loop in simulation: pse-robot nodes drive pse mocap, beside pse eval", pse::tools::Robots},
    {"chaos", "", "pse up with random SIGKILLs; checks and prints the invariants as JSON", pse::tools::Chaos},
    {"soak", "", "pse up left alone for M minutes: every service's memory, threads, fds, DDS endpoints", pse::tools::Soak},
    {"security", "init", "DDS Security material: CA, per-role identities and permissions", pse::tools::SecurityInit},
    {"eval", "", "a weights file's return, success and risky-state rate over N episodes", pse::tools::Eval},
};

void PrintHelp() {
  std::printf("usage: pse COMMAND [SUBCOMMAND] [flags]   (pse COMMAND SUBCOMMAND --help for details)\n\n");
  std::printf("PSE multi-robot training service: Partial Symmetry Exploitation over DDS.\n\ncommands:\n");
  for (const Command& c : kCommands) {
    std::string name = std::string(c.group) + (c.name[0] ? " " : "") + c.name;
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
    const bool has_sub = c.name[0] != '\0';
    if (has_sub && (args.size() < 2 || args[1] != c.name)) continue;
    const std::string display = std::string("pse ") + c.group + (has_sub ? " " : "") + c.name;
    try {
      return c.run(pse::tools::Args(args.begin() + (has_sub ? 2 : 1), args.end()));
    } catch (const pse::Error& e) {
      std::fprintf(stderr, "%s: %s\n", display.c_str(), e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: unexpected error: %s\n", display.c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "pse: unknown command '%s%s%s' (see pse --help)\n", args[0].c_str(),
               args.size() > 1 ? " " : "", args.size() > 1 ? args[1].c_str() : "");
  return 2;
}
