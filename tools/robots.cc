// pse mocap, pse robots: the robot loop closed in simulation. pse mocap is the
// motion-capture stand-in alone (robot/mocap_bridge.h), for policy nodes
// started elsewhere; pse robots starts the pse-robot processes too, runs the
// episodes and sets the loop's numbers beside pse eval's on the same weights
// and seeds.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "core/bus/participant.h"
#include "core/config/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/flags.h"
#include "core/process.h"
#include "core/service.h"
#include "nn/torch_policy.h"
#include "robot/mocap_bridge.h"
#include "sim/task_specs.h"
#include "tools/commands.h"
#include "tools/export_actor.h"
#include "tools/weights_file.h"

namespace pse::tools {
namespace {

namespace fs = std::filesystem;

void AddMocapFlags(Flags& flags) {
  flags.String("config", "", "the run's config: task options, level, DDS domain (required)")
      .Int("episodes", 20, "episodes to run")
      .Int("seed", 1000000, "first episode's seed (pse eval --seed)")
      .Double("speed", 1.0, "real-time factor: the world steps this many times faster than real time")
      .String("namespace-prefix", "robot_", "robot I's ROS 2 namespace is /<prefix>I")
      .Double("level", -1, "symmetry-breaking level (default: the config's)")
      .Int("start-timeout", 20, "seconds for every robot to answer an episode's first poses")
      .Bool("json", "print one JSON object");
}

robot::MocapOptions MocapOptionsFromFlags(const Flags& flags) {
  robot::MocapOptions o;
  o.episodes = static_cast<int>(flags.GetInt("episodes"));
  o.seed = static_cast<uint64_t>(flags.GetInt("seed"));
  o.speed = flags.GetDouble("speed");
  o.namespace_prefix = flags.GetString("namespace-prefix");
  o.start_timeout = std::chrono::seconds(flags.GetInt("start-timeout"));
  o.stopping = StopRequested;
  return o;
}

std::string EvalJson(const rollout::EvalResult& r) {
  char text[256];
  std::snprintf(text, sizeof(text),
                "{\"episodes\": %d, \"steps\": %d, \"mean_return\": %.6g, \"std_return\": %.6g, "
                "\"mean_return_per_agent\": %.6g, \"success_rate\": %.6g, \"risky_state_rate\": %.6g, "
                "\"collisions_per_episode\": %.6g}",
                r.episodes, r.steps, r.mean_return, r.std_return, r.mean_return_per_agent, r.success_rate,
                r.risky_state_rate, r.collisions_per_episode);
  return text;
}

std::string MocapJson(const robot::MocapResult& m) {
  char text[512];
  std::snprintf(text, sizeof(text),
                "\"loop\": %s, \"commands_on_time\": %lld, \"commands_late\": %lld, \"commands_missing\": %lld, "
                "\"latency_ms_p50\": %.3f, \"latency_ms_p99\": %.3f, \"command_hz\": %.3f, \"step_hz\": %.3f",
                EvalJson(m.eval).c_str(), static_cast<long long>(m.commands_on_time),
                static_cast<long long>(m.commands_late), static_cast<long long>(m.commands_missing),
                m.LatencyQuantile(0.5), m.LatencyQuantile(0.99), m.command_hz, m.step_hz);
  return text;
}

void PrintRow(const char* who, const rollout::EvalResult& r) {
  std::printf("  %-16s %8.1f ± %-7.1f %8.2f %10.4f %10.2f\n", who, r.mean_return, r.std_return, r.success_rate,
              r.risky_state_rate, r.collisions_per_episode);
}

void PrintLoop(const robot::MocapResult& m, double speed) {
  const double all = static_cast<double>(m.commands_on_time + m.commands_late + m.commands_missing);
  std::printf("  commands: %.1f%% on time, %.1f%% late, %.1f%% missing; %.2f Hz per robot (%.2f Hz of sim time); "
              "%.2f steps/s\n",
              100 * m.commands_on_time / std::max(1.0, all), 100 * m.commands_late / std::max(1.0, all),
              100 * m.commands_missing / std::max(1.0, all), m.command_hz, m.command_hz / speed, m.step_hz);
  std::printf("  latency, pose stamp → command received: p50 %.2f ms, p99 %.2f ms (%zu commands)\n",
              m.LatencyQuantile(0.5), m.LatencyQuantile(0.99), m.latency_ms.size());
}

// The run's config, at --level if given. pse robots hands its robots the same file: they observe
// what the level does not change (poses, goals, obstacles).
proto::ExperimentConfig RequiredConfig(const Flags& flags) {
  if (flags.GetString("config").empty()) throw Error("give --config FILE (the run's config)");
  proto::ExperimentConfig config = config::LoadConfig(flags.GetString("config"));
  if (flags.GetDouble("level") >= 0) config.set_level(flags.GetDouble("level"));
  return config;
}

}  // namespace

int Mocap(const Args& args) {
  Flags flags("pse mocap --config FILE [--episodes 20] [--speed 1]",
              "The motion-capture stand-in: steps the config's formation-change world in real time, publishes\n"
              "every robot's pose as a ROS 2 PoseStamped on rt/<prefix>I/pose and applies the Twist commands\n"
              "heard on rt/<prefix>I/cmd_vel as wheel speeds. Start one pse-robot per robot to drive it\n"
              "(or let pse robots start them). Prints what pse eval prints, and the loop's timing.");
  AddMocapFlags(flags);
  if (!flags.Parse(args)) return 0;
  const proto::ExperimentConfig config = RequiredConfig(flags);
  InstallStopHandlers();
  bus::Participant participant(bus::BusOptionsFromConfig(config, "robot"));
  robot::MocapOptions options = MocapOptionsFromFlags(flags);
  const bool json = flags.GetBool("json");
  if (!json) {
    options.on_episode = [](int e, const rollout::EvalResult& r) {
      std::printf("episode %d: %d steps so far, success %.2f, risky %.4f\n", e + 1, r.steps, r.success_rate,
                  r.risky_state_rate);
      std::fflush(stdout);
    };
    std::printf("mocap: %d episodes from seed %d at %.2g× real time; waiting for the robots' commands\n",
                options.episodes, static_cast<int>(options.seed), options.speed);
    std::fflush(stdout);
  }
  const robot::MocapResult m = robot::RunMocap(participant, config, options);
  if (json) {
    std::printf("{%s}\n", MocapJson(m).c_str());
  } else {
    std::printf("  %-16s %8s   %-7s %8s %10s %10s\n", "", "return", "", "success", "risky", "contacts/ep");
    PrintRow("mocap loop", m.eval);
    PrintLoop(m, options.speed);
  }
  return 0;
}

int Robots(const Args& args) {
  Flags flags("pse robots --config FILE --weights FILE [--robots 8] [--episodes 20] [--speed 1]",
              "The robot loop closed in simulation: starts --robots pse-robot processes (the 8 robots split\n"
              "among them), runs pse mocap's world for --episodes, then pse eval on the same weights and seeds,\n"
              "and prints both: what the loop costs a policy that pse eval measured. Logs in --logs.");
  AddMocapFlags(flags);
  flags.String("weights", "", "weights file the robots drive with (pse pull-weights; required)")
      .Int("robots", 8, "pse-robot processes (1, 2, 4 or 8)")
      .Double("hz", 10, "each robot's commands per second of sim time (× --speed in wall time)")
      .Int("stale-ms", 300, "a pose older than this stops a robot (wall ms; ÷ --speed in sim time)")
      .String("logs", "runs/robots", "folder for the robots' logs");
  if (!flags.Parse(args)) return 0;
  const proto::ExperimentConfig config = RequiredConfig(flags);
  if (flags.GetString("weights").empty()) throw Error("give --weights FILE (pse pull-weights writes one)");
  const int processes = static_cast<int>(flags.GetInt("robots"));
  if (processes != 1 && processes != 2 && processes != 4 && processes != 8) {
    throw Error("--robots must be 1, 2, 4 or 8 (the 8 robots split evenly), got " + std::to_string(processes));
  }
  const proto::WeightsSnapshot snapshot = ReadWeightsFile(flags.GetString("weights"));
  InstallStopHandlers();
  fs::create_directories(flags.GetString("logs"));
  const std::string bin = fs::path(SelfExecutable()).parent_path().string() + "/pse-robot";
  const double speed = flags.GetDouble("speed");
  // The robots drive the snapshot as a file: pse-robot reads weights files only, so a checkpoint is unpacked.
  const std::string weights = flags.GetString("logs") + "/weights.pb";
  WriteFileAtomically(weights, snapshot.SerializeAsString());
  std::vector<std::unique_ptr<ChildProcess>> robots;
  const int per = 8 / processes;
  for (int p = 0; p < processes; ++p) {
    const std::string range = per == 1 ? std::to_string(p) : std::to_string(p * per) + "-" + std::to_string(p * per + per - 1);
    SpawnOptions spawn;
    spawn.stdout_file = flags.GetString("logs") + "/robot-" + std::to_string(p) + ".log";
    robots.push_back(std::make_unique<ChildProcess>(
        std::vector<std::string>{bin, "--config", flags.GetString("config"), "--robot", range, "--weights", weights,
                                 "--pin-weights",
                                 "--hz", std::to_string(flags.GetDouble("hz") * speed), "--stale-ms",
                                 std::to_string(flags.GetInt("stale-ms")), "--namespace-prefix",
                                 flags.GetString("namespace-prefix")},
        spawn));
  }
  const bool json = flags.GetBool("json");
  if (!json) {
    std::printf("robots: %d pse-robot process(es) driving 8 robots with weights v%llu; logs in %s\n", processes,
                static_cast<unsigned long long>(snapshot.version()), flags.GetString("logs").c_str());
    std::fflush(stdout);
  }
  bus::Participant participant(bus::BusOptionsFromConfig(config, "robot"));
  robot::MocapOptions options = MocapOptionsFromFlags(flags);
  int died = -1;  // A robot process that exited: the loop cannot go on without it.
  options.stopping = [&] {
    for (int p = 0; p < processes && died < 0; ++p) died = robots[static_cast<size_t>(p)]->running() ? -1 : p;
    return died >= 0 || StopRequested();
  };
  if (!json) {
    options.on_episode = [](int e, const rollout::EvalResult& r) {
      std::printf("episode %d: success %.2f, risky %.4f\n", e + 1, r.success_rate, r.risky_state_rate);
      std::fflush(stdout);
    };
  }
  const robot::MocapResult m = robot::RunMocap(participant, config, options);
  for (auto& r : robots) r->Stop(std::chrono::milliseconds(3000));
  if (died >= 0) {
    const std::string log = flags.GetString("logs") + "/robot-" + std::to_string(died) + ".log";
    const std::string text = ReadWholeFile(log).value_or("");
    const size_t cut = text.rfind('\n', text.size() >= 2 ? text.size() - 2 : 0);
    throw Error("pse-robot process " + std::to_string(died) + " exited: " +
                (cut == std::string::npos ? text : text.substr(cut + 1)) + " (" + log + ")");
  }
  if (StopRequested()) return 130;

  sim::EnvOptions env = sim::EnvOptionsFromConfig(config);
  env.discrete_wheels = false;
  FitEnvToPolicy(proto::FORMATION_CHANGE, snapshot.spec(), &env);
  rollout::EvalOptions eval_options;
  eval_options.episodes = options.episodes;
  eval_options.seed = options.seed;
  const rollout::EvalResult eval =
      rollout::EvaluatePolicy(*nn::MakePolicy(snapshot), proto::FORMATION_CHANGE, env, eval_options);
  if (json) {
    std::printf("{\"robots\": %d, \"version\": %llu, \"speed\": %g, %s, \"eval\": %s}\n", processes,
                static_cast<unsigned long long>(snapshot.version()), speed, MocapJson(m).c_str(),
                EvalJson(eval).c_str());
  } else {
    std::printf("  %-16s %8s   %-7s %8s %10s %10s\n", "", "return", "", "success", "risky", "contacts/ep");
    PrintRow("mocap + robots", m.eval);
    PrintRow("pse eval", eval);
    PrintLoop(m, speed);
  }
  return 0;
}

int Export(const Args& args) {
  Flags flags("pse export --weights FILE (--onnx OUT.onnx | --torchscript OUT.pt) [--config FILE]",
              "Writes a weights file's actor in a format robot stacks load: ONNX (ONNX Runtime, TensorRT,\n"
              "OpenVINO; nn/onnx_export.h: inputs, outputs and metadata) or TorchScript. With --config the\n"
              "ONNX metadata names the task and its action's meaning (formation change: the wheel speeds).");
  flags.String("weights", "", "weights file (pse pull-weights) or a checkpoint")
      .String("onnx", "", "write an ONNX model here")
      .String("torchscript", "", "write a TorchScript module here")
      .String("config", "", "the run's config, for the task in the ONNX metadata");
  if (!flags.Parse(args)) return 0;
  if (flags.GetString("weights").empty()) throw Error("give --weights FILE");
  if (flags.GetString("onnx").empty() && flags.GetString("torchscript").empty()) {
    throw Error("give --onnx OUT.onnx or --torchscript OUT.pt");
  }
  const proto::WeightsSnapshot snapshot = ReadWeightsFile(flags.GetString("weights"));
  const std::optional<proto::Task> task =
      flags.GetString("config").empty() ? std::nullopt
                                        : std::optional<proto::Task>(config::LoadConfig(flags.GetString("config")).task());
  for (const std::string& out : {flags.GetString("onnx"), flags.GetString("torchscript")}) {
    if (out.empty()) continue;
    ExportActor(snapshot, out, task);
    std::printf("%s: %s (weights v%llu)\n", ExportKind(out).c_str(), out.c_str(),
                static_cast<unsigned long long>(snapshot.version()));
  }
  return 0;
}

}  // namespace pse::tools
