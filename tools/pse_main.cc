// `pse`: the one command of the project. `pse --help` lists the subcommands;
// `pse SUBCOMMAND --help` explains one. This binary links no LibTorch, so the
// service's commands start at once; the rest (nullptr below) run in pse-torch.
#include <vector>

#include "tools/command_line.h"

namespace pse::tools {
namespace {

const std::vector<Command> kCommands = {
    {"config", "check", "validate a config file and print it with every default", ConfigCheck},
    {"bench", "bus", "trajectory throughput over the bus vs raw DDS, two processes", BenchBus},
    {"bench", "sim", "environment steps/s vs raw Bullet stepping, per task and level", BenchSim},
    {"bench", "inference", "actor forward: Eigen path vs LibTorch, batch 1/8/32", nullptr},
    {"bench", "learner", "update samples/s and the pse/baseline cost ratio (MAPPO, QMIX, MADDPG)", nullptr},
    {"bench", "learners", "MAPPO iterations/s: one learner vs two data-parallel ranks over c10d Gloo", nullptr},
    {"bench", "replay", "off-policy replay table insert/sample rate vs a plain in-process copy", BenchReplay},
    {"bench", "train", "pse train's env steps/s and its time split: env, inference, update", nullptr},
    {"bench", "pipeline", "time to a return, trained steps/s and dropped share: pse up vs pse train", BenchPipeline},
    {"quantify", "", "symmetry degree D of a task at a level (paired rollouts)", nullptr},
    {"render", "", "top-down PNG of an episode's trajectories", nullptr},
    {"train", "", "single-process MAPPO training (baseline, se, pse)", nullptr},
    {"experiment", "", "grid of train runs over variants × levels × seeds, with plots", Experiment},
    {"up", "", "the local training cluster: replay, quantifier, learner, N actors", Up},
    {"status", "", "a run's newest weights version and symmetry estimate", Status},
    {"pull-weights", "", "the newest weights of a run to a file (and an ONNX or TorchScript export)", nullptr},
    {"export", "", "a weights file's actor as an ONNX model or a TorchScript module", nullptr},
    {"mocap", "", "the motion-capture stand-in: a real-time world publishing ROS 2 poses, taking Twists", nullptr},
    {"robots", "", "the robot loop in simulation: pse-robot nodes drive pse mocap, beside pse eval", nullptr},
    {"chaos", "", "pse up with random SIGKILLs; checks and prints the invariants as JSON", Chaos},
    {"soak", "", "pse up left alone for M minutes: every service's memory, threads, fds, DDS endpoints", Soak},
    {"security", "init", "DDS Security material: CA, per-role identities and permissions", SecurityInit},
    {"eval", "", "a weights file's return, success and risky-state rate over N episodes", nullptr},
};

}  // namespace
}  // namespace pse::tools

int main(int argc, char** argv) { return pse::tools::CommandMain(pse::tools::kCommands, "pse", argc, argv); }
