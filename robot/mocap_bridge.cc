#include "robot/mocap_bridge.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "core/error.h"
#include "robot/robot_messages.h"
#include "robot/ros2_endpoints.h"
#include "sim/make_env.h"
#include "sim/task_specs.h"
#include "sim/tasks/formation_change.h"

namespace pse::robot {
namespace {

using Clock = std::chrono::steady_clock;

int64_t UnixNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A robot's newest command and the pose stamp it answers.
struct HeardCommand {
  Eigen::Vector2d wheels = Eigen::Vector2d::Zero();
  int64_t answers_ns = 0;
};

}  // namespace

double MocapResult::LatencyQuantile(double q) const {
  if (latency_ms.empty()) return 0;
  std::vector<double> sorted = latency_ms;
  std::sort(sorted.begin(), sorted.end());
  const size_t k = static_cast<size_t>(std::lround(q * static_cast<double>(sorted.size() - 1)));
  return sorted[std::min(k, sorted.size() - 1)];
}

MocapResult RunMocap(bus::Participant& participant, const proto::ExperimentConfig& config, const MocapOptions& options) {
  if (config.task() != proto::FORMATION_CHANGE) {
    throw Error("pse mocap: the loop with robots is formation change's (differential drive); the config's task is " +
                proto::Task_Name(config.task()));
  }
  if (!(options.speed > 0 && options.speed <= 20)) throw Error("pse mocap: --speed must be in (0, 20]");
  if (options.episodes <= 0) throw Error("pse mocap: --episodes must be positive");
  sim::EnvOptions env_options = sim::EnvOptionsFromConfig(config);
  env_options.discrete_wheels = false;  // Commands are twists: wheel speeds, whatever the learner used.
  env_options.formation_change.contact_ends_episode = false;  // Whole episodes, as pse eval measures.
  const std::unique_ptr<sim::Env> env = sim::MakeEnv(proto::FORMATION_CHANGE, env_options);
  const int n = env->spec().num_agents;
  const DifferentialDrive drive{sim::FormationChangeTask::kMaxWheelSpeed, sim::FormationChangeTask::kAxle};

  std::vector<std::unique_ptr<Ros2Writer>> poses;
  std::vector<std::unique_ptr<Ros2Reader>> commands;
  for (int i = 0; i < n; ++i) {
    poses.push_back(std::make_unique<Ros2Writer>(participant, &geometry_msgs_msg_dds__PoseStamped__desc,
                                                 PoseTopic(options.namespace_prefix, i), Ros2Qos::kSensorData));
    commands.push_back(std::make_unique<Ros2Reader>(participant, &geometry_msgs_msg_dds__Twist__desc,
                                                    CommandTopic(options.namespace_prefix, i), Ros2Qos::kDefault));
  }
  Ros2WaitSet arrivals(participant);
  for (const auto& c : commands) arrivals.Add(*c);
  MocapResult result;
  rollout::EvalTally tally(env->spec());
  std::vector<HeardCommand> heard(static_cast<size_t>(n));
  int64_t last_stamp_ns = 0, received = 0, received_stepping = 0;
  std::set<int64_t> episode_stamps;  // The stamps of this episode's poses: what a command can answer.

  auto publish_poses = [&] {
    last_stamp_ns = std::max(UnixNowNs(), last_stamp_ns + 1);  // Strictly increasing: stamps name the poses.
    episode_stamps.insert(last_stamp_ns);
    const sim::World& world = env->world();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d h = world.Heading(i);
      const auto msg = MakePoseStamped(world.Position(i), std::atan2(h.y(), h.x()), last_stamp_ns);
      poses[static_cast<size_t>(i)]->Write(&msg, last_stamp_ns);
    }
  };
  auto listen = [&] {
    for (int i = 0; i < n; ++i) {
      commands[static_cast<size_t>(i)]->Take([&](const void* sample, int64_t source_ns) {
        const auto wheels = WheelsOfTwist(drive, *static_cast<const geometry_msgs_msg_dds__Twist_*>(sample));
        if (!wheels) return;  // Not finite: the robot's previous command stands.
        ++received;
        heard[static_cast<size_t>(i)] = {*wheels, source_ns};
        if (episode_stamps.count(source_ns)) {  // A stop (or a command of another episode) answers none.
          result.latency_ms.push_back(1e-6 * static_cast<double>(UnixNowNs() - source_ns));
        }
      });
    }
  };
  // Takes commands as they arrive until `deadline` (so their latency is timed at arrival).
  auto listen_until = [&](Clock::time_point deadline) {
    listen();
    while (arrivals.WaitUntil(deadline)) listen();
  };
  auto answered = [&](int i) { return episode_stamps.count(heard[static_cast<size_t>(i)].answers_ns) > 0; };

  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(env->spec().world.control_dt / options.speed));
  Clock::duration stepping{0};
  Eigen::MatrixXf actions(n, 2);
  for (int e = 0; e < options.episodes && !options.stopping(); ++e) {
    env->Reset(options.seed + static_cast<uint64_t>(e));
    // Poses until every robot has answered one of this episode's.
    episode_stamps.clear();
    const auto give_up = Clock::now() + options.start_timeout;
    for (auto next = Clock::now();; next += period) {
      publish_poses();
      listen_until(next + period);
      int silent = 0;
      std::string who;
      for (int i = 0; i < n; ++i) {
        if (!answered(i)) who += (silent++ ? ", " : "") + std::to_string(i);
      }
      if (silent == 0) break;
      if (options.stopping()) return result;
      if (Clock::now() > give_up) {
        throw Error("pse mocap: robot(s) " + who + " did not answer the poses of episode " + std::to_string(e) +
                    " within " + std::to_string(options.start_timeout.count() / 1000) + " s (is a pse-robot running " +
                    "for each, on DDS domain " + std::to_string(config.bus().dds_domain()) + " with --namespace-prefix " +
                    options.namespace_prefix + "?)");
      }
    }
    const auto episode_start = Clock::now();
    const int64_t received_before = received;
    auto next = episode_start;
    for (bool done = false; !done && !options.stopping();) {
      next += period;
      listen_until(next);
      for (int i = 0; i < n; ++i) {
        const HeardCommand& c = heard[static_cast<size_t>(i)];
        if (!answered(i)) {
          ++result.commands_missing;
          actions.row(i).setZero();
          continue;
        }
        ++(c.answers_ns == last_stamp_ns ? result.commands_on_time : result.commands_late);
        actions.row(i) = c.wheels.cast<float>().transpose();
      }
      const sim::StepResult step = env->Step(actions);
      tally.AddStep(step);
      done = step.done;
      publish_poses();
    }
    stepping += Clock::now() - episode_start;
    received_stepping += received - received_before;
    result.eval = tally.Result();
    if (options.on_episode) options.on_episode(e, result.eval);
  }
  const double stepped = std::chrono::duration<double>(stepping).count();
  result.eval = tally.Result();
  result.command_hz = stepped > 0 ? static_cast<double>(received_stepping) / (n * stepped) : 0;
  result.step_hz = stepped > 0 ? result.eval.steps / stepped : 0;
  return result;
}

}  // namespace pse::robot
