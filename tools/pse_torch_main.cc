// `pse-torch`: the commands of `pse` that train, load or export a network
// and so need LibTorch (about half a second to load). `pse` execs this binary
// for them; users run them as `pse COMMAND`.
#include <vector>

#include "tools/command_line.h"

namespace pse::tools {
namespace {

// Their summaries are in pse's table (tools/pse_main.cc), which lists them.
const std::vector<Command> kCommands = {
    {"bench", "inference", nullptr, BenchInference},
    {"bench", "learner", nullptr, BenchLearner},
    {"bench", "learners", nullptr, BenchLearners},
    {"bench", "train", nullptr, BenchTrain},
    {"quantify", "", nullptr, Quantify},
    {"render", "", nullptr, Render},
    {"train", "", nullptr, Train},
    {"pull-weights", "", nullptr, PullWeights},
    {"export", "", nullptr, Export},
    {"mocap", "", nullptr, Mocap},
    {"robots", "", nullptr, Robots},
    {"eval", "", nullptr, Eval},
};

}  // namespace
}  // namespace pse::tools

int main(int argc, char** argv) {
  return pse::tools::CommandMain(pse::tools::kCommands, "pse-torch", argc, argv,
                                 "pse-torch runs the LibTorch commands of pse; run them as `pse COMMAND` (see pse --help)");
}
