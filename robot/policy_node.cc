#include "robot/policy_node.h"

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <random>
#include <thread>

#include "core/bus/topics.h"
#include "core/error.h"
#include "core/file_io.h"
#include "nn/eigen_policy.h"
#include "robot/pose_board.h"
#include "robot/robot_messages.h"
#include "robot/ros2_endpoints.h"
#include "rollout/gated_weights.h"
#include "rollout/policy_fit.h"
#include "sim/task_specs.h"
#include "sim/tasks/formation_change.h"

namespace pse::robot {
namespace {

using Clock = std::chrono::steady_clock;
using Task = sim::FormationChangeTask;

proto::WeightsSnapshot ReadSnapshotFile(const std::string& path) {
  const std::optional<std::string> bytes = ReadWholeFile(path);
  if (!bytes) throw Error("pse-robot: cannot read the weights file " + path);
  proto::WeightsSnapshot snapshot;
  if (!snapshot.ParseFromString(*bytes) || snapshot.tensors_size() == 0) {
    throw Error("pse-robot: " + path + " is not a weights file (pse pull-weights writes one)");
  }
  return snapshot;
}

// What one driven robot publishes and counts.
struct DrivenRobot {
  int index = 0;
  std::unique_ptr<Ros2Writer> command;
  prometheus::Counter* driven = nullptr;       // Commands from the policy.
  prometheus::Counter* stopped_stale = nullptr;  // Zero commands: a pose missing or too old.
  prometheus::Counter* stopped_weights = nullptr;  // Zero commands: no weights yet.
  std::string stop_reason;  // Why it stands now; "" while it drives (or before the first command).
};

}  // namespace

std::vector<int> ParseRobotList(const std::string& text, int robots) {
  std::vector<int> out;
  size_t start = 0;
  auto number = [&](const std::string& s) {
    size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || v < 0 || v >= robots) {
      throw Error("--robot: '" + s + "' is not a robot index in [0, " + std::to_string(robots) + ")");
    }
    return v;
  };
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    const std::string part = text.substr(start, comma - start);
    const size_t dash = part.find('-');
    const int first = number(dash == std::string::npos ? part : part.substr(0, dash));
    const int last = dash == std::string::npos ? first : number(part.substr(dash + 1));
    if (last < first) throw Error("--robot: range '" + part + "' runs backwards");
    for (int i = first; i <= last; ++i) {
      if (std::find(out.begin(), out.end(), i) != out.end()) throw Error("--robot: robot " + std::to_string(i) + " twice");
      out.push_back(i);
    }
    start = comma + 1;
  }
  return out;
}

void RunPolicyNode(ServiceContext& ctx, const PolicyNodeOptions& options) {
  const proto::ExperimentConfig& config = ctx.config();
  if (config.task() != proto::FORMATION_CHANGE) {
    throw Error("pse-robot drives formation-change robots (differential drive, motion-capture poses); the config's "
                "task is " + proto::Task_Name(config.task()));
  }
  if (!(options.hz > 0 && options.hz <= 1000)) throw Error("pse-robot: --hz must be in (0, 1000]");
  if (options.robots.empty()) throw Error("pse-robot: give --robot I (the robot this node drives)");
  const sim::EnvOptions env = sim::EnvOptionsFromConfig(config);
  const sim::FormationChangeObserver observer(8, env.discrete_wheels, env.formation_change);
  const int n = observer.spec().num_agents;
  const Eigen::VectorXd goals = observer.DefaultGoals();
  const DifferentialDrive drive{Task::kMaxWheelSpeed, Task::kAxle};

  ctx.StartMetrics(0);
  auto& registry = ctx.metrics().registry();
  auto& commands = prometheus::BuildCounter()
                       .Name("pse_robot_commands_total")
                       .Help("Wheel commands published, by what set them: the policy, or a stop (stale_pose: a pose "
                             "missing or older than --stale-ms; no_weights: none yet).")
                       .Register(registry);
  auto& poses_rejected = prometheus::BuildCounter()
                             .Name("pse_robot_poses_rejected_total")
                             .Help("Poses dropped: a value not finite, no heading, or older than the one held.")
                             .Register(registry)
                             .Add({});
  auto& weights_unfit = prometheus::BuildCounter()
                            .Name("pse_robot_weights_unfit_total")
                            .Help("Snapshots that passed the gate but do not fit the task (kept driving the old ones).")
                            .Register(registry)
                            .Add({});
  auto& version_gauge = prometheus::BuildGauge()
                            .Name("pse_policy_version")
                            .Help("Weights version in use (0: none yet).")
                            .Register(registry)
                            .Add({{"robot_node", ctx.flags().GetString("robot")}});

  std::vector<std::unique_ptr<Ros2Reader>> poses;
  for (int j = 0; j < n; ++j) {
    poses.push_back(std::make_unique<Ros2Reader>(ctx.bus(), &geometry_msgs_msg_dds__PoseStamped__desc,
                                                 PoseTopic(options.namespace_prefix, j), Ros2Qos::kSensorData));
  }
  std::vector<DrivenRobot> driven;
  for (int r : options.robots) {
    if (r < 0 || r >= n) throw Error("pse-robot: robot " + std::to_string(r) + " is not in [0, " + std::to_string(n) + ")");
    DrivenRobot d;
    d.index = r;
    d.command = std::make_unique<Ros2Writer>(ctx.bus(), &geometry_msgs_msg_dds__Twist__desc,
                                             CommandTopic(options.namespace_prefix, r), Ros2Qos::kDefault);
    const std::string label = std::to_string(r);
    d.driven = &commands.Add({{"robot", label}, {"set_by", "policy"}});
    d.stopped_stale = &commands.Add({{"robot", label}, {"set_by", "stale_pose"}});
    d.stopped_weights = &commands.Add({{"robot", label}, {"set_by", "no_weights"}});
    driven.push_back(std::move(d));
  }

  // The policy in use; swapped only for a newer snapshot that fits the task.
  std::optional<nn::EigenPolicy> policy;
  auto adopt = [&](const proto::WeightsSnapshot& s, const std::string& from) {
    try {
      rollout::CheckPolicyFitsTask(s.spec(),
                                   Task::MakeSpec(n, s.spec().discrete_actions(), env.formation_change));
      policy = nn::EigenPolicy::FromSnapshot(s);
      version_gauge.Set(static_cast<double>(s.version()));
      spdlog::info("pse-robot: driving with weights v{} ({})", s.version(), from);
    } catch (const Error& e) {
      weights_unfit.Increment();
      spdlog::warn("pse-robot: weights v{} from {} not used: {}", s.version(), from, e.what());
    }
  };
  if (!options.weights_file.empty()) {
    const proto::WeightsSnapshot s = ReadSnapshotFile(options.weights_file);
    adopt(s, options.weights_file);
    if (!policy) throw Error("pse-robot: the weights in " + options.weights_file + " do not fit the config's task");
  }
  if (options.pin_weights && !policy) throw Error("pse-robot: --pin-weights needs --weights FILE");
  // Whatever ends the loop — a stop, the duration, an exception — the robots stand: none keeps its last command.
  struct StandOnExit {
    std::vector<DrivenRobot>& robots;
    ~StandOnExit() {
      const geometry_msgs_msg_dds__Twist_ zero{};
      for (DrivenRobot& d : robots) d.command->Write(&zero);
    }
  } stand_on_exit{driven};
  rollout::GatedWeightsReader weights(ctx.bus(), config);
  weights.on_refused = [&ctx](const std::string& reason, const std::string& detail) {
    ctx.bus().stats().RecordDrop(bus::topics::kWeights.name, reason, detail);
  };
  bool following_topic = false;
  uint64_t topic_version = 0, topic_epoch = 0;
  PoseBoard board(n, options.stale);
  std::mt19937_64 rng(config.seed());  // Unused by the mode; Act takes a stream.
  Eigen::MatrixXf obs(1, observer.spec().obs_dim);
  spdlog::info("pse-robot: driving robot(s) {} at {} Hz on {}*/cmd_vel, poses from {}*/pose (stale after {} ms)",
               ctx.flags().GetString("robot"), options.hz, Ros2DdsTopic(options.namespace_prefix),
               Ros2DdsTopic(options.namespace_prefix), options.stale.count());

  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / options.hz));
  const auto end = options.duration_s > 0
                       ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(options.duration_s))
                       : Clock::time_point::max();
  auto next = Clock::now();
  while (!ctx.stopping() && Clock::now() < end) {
    for (int j = 0; j < n; ++j) {
      poses[static_cast<size_t>(j)]->Take([&](const void* sample, int64_t) {
        const auto pose = PlanarPoseOf(*static_cast<const geometry_msgs_msg_dds__PoseStamped_*>(sample));
        if (!pose || !board.Record(j, *pose, Clock::now())) poses_rejected.Increment();
      });
    }
    if (!options.pin_weights) weights.Listen(std::chrono::milliseconds(0));
    if (weights.newest()) {  // The gate decided it is the one to follow; a file's weights yield only to newer ones.
      const proto::WeightsSnapshot& w = *weights.newest();
      const bool changed = following_topic ? w.version() != topic_version || w.learner_epoch() != topic_epoch
                                           : !policy || w.version() > policy->version();
      if (changed) {
        adopt(w, "the weights topic");
        following_topic = true;
        topic_version = w.version();
        topic_epoch = w.learner_epoch();
      }
    }
    std::string why;
    const std::optional<sim::RobotKinematics> kinematics = board.Fresh(Clock::now(), options.stale, &why);
    for (DrivenRobot& d : driven) {
      geometry_msgs_msg_dds__Twist_ twist{};
      int64_t answers = 0;  // The pose stamp this command answers (0: none, a stop).
      std::string reason;
      if (!policy) {
        reason = "no weights yet";
        d.stopped_weights->Increment();
      } else if (!kinematics) {
        reason = why;
        d.stopped_stale->Increment();
      } else {
        observer.ObserveRobot(d.index, *kinematics, goals, obs.data());
        const Eigen::MatrixXf a = policy->Act(obs, rng, /*deterministic=*/true).actions;
        const Eigen::Vector2d wheels = policy->spec().discrete_actions()
                                           ? Task::WheelsOfAction(static_cast<int>(a(0, 0)))
                                           : Eigen::Vector2d(a(0, 0), a(0, 1));
        twist = TwistOfWheels(drive, wheels.x(), wheels.y());
        answers = board.stamp_ns(d.index);
        d.driven->Increment();
      }
      d.command->Write(&twist, answers);
      if (reason.empty() != d.stop_reason.empty()) {
        if (reason.empty()) {
          spdlog::info("pse-robot: robot {} drives", d.index);
        } else {
          spdlog::warn("pse-robot: robot {} stopped: {}", d.index, reason);
        }
      }
      d.stop_reason = reason;
    }
    next += period;
    const auto now = Clock::now();
    if (next < now) next = now;  // Fell behind: no burst of commands to catch up.
    std::this_thread::sleep_until(std::min(next, end));
  }
  spdlog::info("pse-robot: stopped; robots stand");
}

}  // namespace pse::robot
