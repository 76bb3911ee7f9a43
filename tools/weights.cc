// pse pull-weights: the newest policy snapshot of a run, from the weights
// topic to a file (and, with --export, to a TorchScript module) — what a robot
// does before it drives. pse eval: that file's policy run for N episodes with
// the paper's real-robot metrics.
#include <chrono>
#include <cstdio>
#include <optional>

#include "core/bus/participant.h"
#include "core/config/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/flags.h"
#include "core/service.h"
#include "core/sha256.h"
#include "proto/checkpoint.pb.h"
#include "rollout/policy_eval.h"
#include "nn/torch_policy.h"
#include "sim/make_env.h"
#include "tools/commands.h"
#include "tools/export_actor.h"
#include "rollout/gated_weights.h"
#include "tools/weights_file.h"

namespace pse::tools {
namespace {

using Clock = std::chrono::steady_clock;

// The config named by --config, or every default (a robot has no config file).
proto::ExperimentConfig ConfigOrDefaults(const std::string& path) {
  return path.empty() ? proto::ExperimentConfig() : config::LoadConfig(path);
}

}  // namespace

int PullWeights(const Args& args) {
  Flags flags("pse pull-weights --run RUN [--out FILE] [--wait S] [--min-version V] [--export FILE.onnx|FILE.pt]",
              "Joins a run's weights topic and writes the newest snapshot to a file. The topic keeps\n"
              "its last sample for late joiners, so a running learner's newest weights arrive at once.\n"
              "Prints the version, algorithm and the file's SHA-256 (compare with sha256sum). The\n"
              "file is a serialized pse.proto.WeightsSnapshot: pse eval runs it without DDS;\n"
              "--export also writes the actor for a robot stack: an ONNX model for a .onnx name\n"
              "(nn/onnx_export.h), else a TorchScript module (nn/torchscript_export.h). Snapshots pass the gate actors use (learner epoch and version\n"
              "checks); refused ones are named on stderr. Exits 1 if no snapshot arrives within --wait.");
  flags.String("run", "", "run id (default: the config's run_id)")
      .String("config", "", "config for the DDS domain and run id (default: built-in defaults)")
      .String("out", "", "output file (default: weights-RUN-vVERSION.pb)")
      .Double("wait", 10.0, "seconds to wait for a snapshot")
      .Int("min-version", 1, "wait for at least this version")
      .String("export", "", "also write the actor here: ONNX for .onnx, else TorchScript")
      .Bool("json", "print one JSON object")
      .String("security-dir", SecurityDirFromEnvironment(),
              "DDS Security material; joins as role robot (default: $PSE_SECURITY_DIR, else the config's)");
  if (!flags.Parse(args)) return 0;
  proto::ExperimentConfig config = ConfigOrDefaults(flags.GetString("config"));
  if (!flags.GetString("run").empty()) config.set_run_id(flags.GetString("run"));
  UseSecurityDir(flags.GetString("security-dir"), &config);
  const uint64_t min_version = static_cast<uint64_t>(std::max<int64_t>(0, flags.GetInt("min-version")));
  const double wait_s = flags.GetDouble("wait");
  const bool json = flags.GetBool("json");
  if (!json) {
    std::printf("waiting up to %.0f s for weights ≥ v%llu of run '%s' on DDS domain %u\n", wait_s,
                static_cast<unsigned long long>(min_version), config.run_id().c_str(), config.bus().dds_domain());
    std::fflush(stdout);
  }
  bus::Participant participant(bus::BusOptionsFromConfig(config, "robot"));
  rollout::GatedWeightsReader weights(participant, config);
  const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(1000 * wait_s));
  while (Clock::now() < deadline && !(weights.newest() && weights.newest()->version() >= min_version)) {
    weights.Listen(std::chrono::milliseconds(100));
  }
  // A robot drives what it pulls: a stranger's snapshot is refused as an actor refuses it, and said.
  if (!weights.refused().empty()) std::fprintf(stderr, "pse pull-weights: %s\n", weights.RefusalSummary().c_str());
  const std::optional<proto::WeightsSnapshot>& newest = weights.newest();
  if (!newest || newest->version() < min_version) {
    std::fprintf(stderr,
                 "pse pull-weights: no weights ≥ v%llu on run '%s' (DDS domain %u) within %.0f s%s; is a learner "
                 "running with --run %s?\n",
                 static_cast<unsigned long long>(min_version), config.run_id().c_str(), config.bus().dds_domain(),
                 wait_s,
                 newest ? (", newest seen v" + std::to_string(newest->version())).c_str() : "",
                 config.run_id().c_str());
    return 1;
  }
  const std::string out = flags.GetString("out").empty()
                              ? "weights-" + config.run_id() + "-v" + std::to_string(newest->version()) + ".pb"
                              : flags.GetString("out");
  const std::string bytes = newest->SerializeAsString();
  WriteFileAtomically(out, bytes);
  const std::string sha = Sha256Hex(bytes);
  const std::string export_path = flags.GetString("export");
  if (!export_path.empty()) {
    ExportActor(*newest, export_path,
                flags.GetString("config").empty() ? std::nullopt : std::optional<proto::Task>(config.task()));
  }
  const std::string algorithm = proto::Algorithm_Name(newest->algorithm());
  if (json) {
    std::printf("{\"run\": \"%s\", \"version\": %llu, \"algorithm\": \"%s\", \"learner_iteration\": %llu, "
                "\"bytes\": %zu, \"sha256\": \"%s\", \"file\": \"%s\", \"export\": \"%s\"}\n",
                config.run_id().c_str(), static_cast<unsigned long long>(newest->version()), algorithm.c_str(),
                static_cast<unsigned long long>(newest->learner_iteration()), bytes.size(), sha.c_str(), out.c_str(),
                flags.GetString("export").c_str());
  } else {
    std::printf("version %llu | algorithm %s | learner iteration %llu | %d tensors, %zu bytes\nsha256 %s  %s\n",
                static_cast<unsigned long long>(newest->version()), algorithm.c_str(),
                static_cast<unsigned long long>(newest->learner_iteration()), newest->tensors_size(), bytes.size(),
                sha.c_str(), out.c_str());
    if (!export_path.empty()) std::printf("%s: %s\n", ExportKind(export_path).c_str(), export_path.c_str());
  }
  return 0;
}

int Eval(const Args& args) {
  Flags flags("pse eval --weights FILE | --random --task T [--level L] [--episodes N] [--json]",
              "Runs a weights file's policy (its mode, as on a robot; --stochastic samples) for N\n"
              "episodes and prints the mean team return, the success rate and the risky-state rate:\n"
              "the share of steps with two robots closer than the task's risky gap (formation change:\n"
              "5 cm between e-puck surfaces, the paper's real-robot metric; other tasks define none).\n"
              "Episode e starts from seed + e: the same flags give the same numbers. --config takes\n"
              "the task, level, wind and terrain from a run's config instead. --random measures\n"
              "uniformly random actions instead of a policy: the floor to compare with.");
  flags.String("weights", "", "weights file from pse pull-weights, or a checkpoint from pse train / the learner")
      .String("task", "", "formation_change, navigation, predator_prey or wildlife (default: the config's)")
      .Double("level", -1, "symmetry-breaking level (default: the config's, else 0)")
      .Int("episodes", 10, "episodes to run")
      .Int("seed", 1, "first episode's seed")
      .Int("terrain-seed", -1, "terrain seed (default: the config's env.terrain_seed): worlds training never saw")
      .String("config", "", "take task, level and fields from this config")
      .Bool("stochastic", "sample actions instead of taking the mode")
      .Bool("random", "uniformly random actions instead of a weights file")
      .Bool("json", "print one JSON object");
  if (!flags.Parse(args)) return 0;
  const bool random = flags.GetBool("random");
  if (random == !flags.GetString("weights").empty()) {
    throw Error("give --weights FILE (pse pull-weights writes one) or --random, not both");
  }
  const proto::WeightsSnapshot snapshot = random ? proto::WeightsSnapshot() : ReadWeightsFile(flags.GetString("weights"));
  const proto::ExperimentConfig config = ConfigOrDefaults(flags.GetString("config"));
  if (flags.GetString("task").empty() && flags.GetString("config").empty()) throw Error("give --task T (or --config)");
  const proto::Task task = flags.GetString("task").empty() ? config.task() : sim::ParseTaskName(flags.GetString("task"));
  sim::EnvOptions env = sim::EnvOptionsFromConfig(config);
  if (flags.GetDouble("level") >= 0) env.level = flags.GetDouble("level");
  if (flags.GetInt("terrain-seed") >= 0) env.terrain_seed = static_cast<uint64_t>(flags.GetInt("terrain-seed"));
  FitEnvToPolicy(task, snapshot.spec(), &env);
  rollout::EvalOptions options;
  options.episodes = static_cast<int>(flags.GetInt("episodes"));
  options.seed = static_cast<uint64_t>(flags.GetInt("seed"));
  options.deterministic = !flags.GetBool("stochastic");
  const auto start = Clock::now();
  const rollout::EvalResult r =
      random ? rollout::EvaluateRandomPolicy(task, env, options)
             : rollout::EvaluatePolicy(*nn::MakePolicy(snapshot), task, env, options);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const std::string name = sim::TaskName(task);
  if (flags.GetBool("json")) {
    std::printf("{\"task\": \"%s\", \"level\": %g, \"version\": %llu, \"episodes\": %d, \"steps\": %d, "
                "\"mean_return\": %.6g, \"std_return\": %.6g, \"mean_return_per_agent\": %.6g, \"success_rate\": %.6g, "
                "\"risky_state_rate\": %s, "
                "\"collisions_per_episode\": %.6g, \"terrain_seed\": %llu, \"seconds\": %.3g}\n",
                name.c_str(), env.level, static_cast<unsigned long long>(snapshot.version()), r.episodes, r.steps,
                r.mean_return, r.std_return, r.mean_return_per_agent, r.success_rate,
                r.defines_risky ? std::to_string(r.risky_state_rate).c_str() : "null", r.collisions_per_episode,
                static_cast<unsigned long long>(env.terrain_seed), seconds);
  } else {
    const std::string who = random ? std::string("random policy") : "weights v" + std::to_string(snapshot.version());
    std::printf("%s level %g, %s, %d episodes (%d steps, %.1f s)\n", name.c_str(), env.level, who.c_str(), r.episodes,
                r.steps, seconds);
    std::printf("  mean return       %.3f ± %.3f  (team: the task's reported scale; per agent %.3f)\n"
                "  success rate      %.3f\n",
                r.mean_return, r.std_return, r.mean_return_per_agent, r.success_rate);
    if (r.defines_risky) {
      std::printf("  risky-state rate  %.4f  (steps with two robots closer than the risky gap)\n", r.risky_state_rate);
    } else {
      std::printf("  risky-state rate  n/a   (%s defines no risky gap)\n", name.c_str());
    }
    std::printf("  collisions/ep     %.2f\n", r.collisions_per_episode);
  }
  return 0;
}

}  // namespace pse::tools
