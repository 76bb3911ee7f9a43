#include "sim/tasks/formation_change.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "sim/arena.h"
#include "sim/geometry.h"

namespace pse::sim {
namespace {

using symmetry::Slot;

constexpr double kMass = 0.15;           // kg, e-puck.
constexpr double kVelocityGain = 10.0;   // 1/s: reaches the commanded speed in one 0.1 s step.
constexpr double kYawGain = 10.0;        // 1/s.
constexpr double kProgressWeight = 100.0, kObstaclePenalty = 0.35;  // Supplement §3.

}  // namespace

FormationChangeTask::FormationChangeTask(int robots, bool discrete_wheels, FormationChangeOptions options)
    : observer_(robots, discrete_wheels, options),
      spec_(observer_.spec()),
      options_(options),
      starts_(spec_.agent_anchors),
      obstacles_(observer_.obstacles()) {}

void FormationChangeTask::Build(World& world) const {
  for (int i = 0; i < spec_.num_agents; ++i) {
    BodyOptions b;
    b.radius = kRobotRadius;
    b.mass = kMass;
    b.friction = 0.3;  // Against each other; the ground has none (wheels are modelled as forces).
    b.yaw_only = true;
    world.AddBody(b);
  }
  for (const auto& o : obstacles_) {
    BodyOptions b;
    b.shape = BodyOptions::Shape::kBox;
    b.mass = 0;
    b.friction = 0;
    b.half_extents = {kObstacleHalf, kObstacleHalf, 0.05};
    b.position = {o.x(), o.y(), 0.05};
    world.AddBody(b);
  }
  AddSquareWalls(world, spec_.arena_half_size);
}

void FormationChangeTask::Reset(World& world, TaskPoints& points, std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> jitter(-0.02, 0.02), yaw_jitter(-0.3, 0.3);
  points.resize(2 * spec_.num_agents);
  for (int i = 0; i < spec_.num_agents; ++i) {
    const Eigen::Vector2d start = starts_[static_cast<size_t>(i)] + Eigen::Vector2d(jitter(rng), jitter(rng));
    const Eigen::Vector2d goal = -starts_[static_cast<size_t>(i)];
    points(2 * i) = goal.x();
    points(2 * i + 1) = goal.y();
    const double yaw = std::atan2(goal.y() - start.y(), goal.x() - start.x()) + yaw_jitter(rng);
    const double z = world.GroundHeight(start.x(), start.y()) + kRobotRadius + 1e-3;
    world.Place(i, {start.x(), start.y(), z}, yaw);
  }
}

void FormationChangeTask::ApplyActions(World& world, const TaskPoints&, const Eigen::MatrixXf& actions) const {
  const double inertia = 0.4 * kMass * kRobotRadius * kRobotRadius;
  const bool discrete = spec_.action.num_actions > 0;
  for (int i = 0; i < spec_.num_agents; ++i) {
    const Eigen::Vector2d wheels = discrete ? WheelsOfAction(static_cast<int>(actions(i, 0)))
                                            : Eigen::Vector2d(actions(i, 0), actions(i, 1));
    const double left = std::clamp(wheels.x(), -1.0, 1.0) * kMaxWheelSpeed;
    const double right = std::clamp(wheels.y(), -1.0, 1.0) * kMaxWheelSpeed;
    const double speed = 0.5 * (left + right), yaw_rate = (right - left) / kAxle;
    // The wheels as a velocity controller: a force towards the commanded
    // body-frame velocity and a torque towards the commanded turn rate.
    const Eigen::Vector2d target = speed * world.Heading(i);
    world.SetForce(i, kMass * kVelocityGain * (target - world.Velocity2(i)));
    world.SetYawTorque(i, inertia * kYawGain * (yaw_rate - world.YawRate(i)));
  }
}

void FormationChangeTask::Observe(const World& world, const TaskPoints& points, Eigen::MatrixXf* obs) const {
  RobotKinematics kinematics;
  for (int i = 0; i < spec_.num_agents; ++i) {
    kinematics.positions.push_back(world.Position2(i));
    kinematics.headings.push_back(world.Heading(i));
    if (options_.observe_velocities) kinematics.velocities.push_back(world.Velocity2(i));
  }
  observer_.Observe(kinematics, points, obs);
}

void FormationChangeTask::State(const World& world, const TaskPoints& points, Eigen::VectorXf* state) const {
  state->resize(spec_.state_dim);
  int k = 0;
  for (int i = 0; i < spec_.num_agents; ++i) {
    Put2(world.Position2(i), state->data(), k);
    Put2(world.Velocity2(i), state->data(), k);
    Put2(world.Heading(i), state->data(), k);
    Put2(Goal(points, i), state->data(), k);
    (*state)(k++) = static_cast<float>(world.YawRate(i));
  }
}

bool FormationChangeTask::Rewards(const World& world, const TaskPoints& points,
                                  const std::vector<Eigen::Vector2d>& before, Eigen::VectorXf* rewards,
                                  StepInfo* info) const {
  const int n = spec_.num_agents;
  const auto pos = Positions(world, 0, n);
  rewards->resize(n);
  const double penalty_distance = 2 * kRobotRadius + options_.robot_penalty_gap;
  const double contact_distance = 2 * kRobotRadius + spec_.collision_margin;
  bool contact = false;
  bool all_at_goal = true;
  double team = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d goal = Goal(points, i), p = pos[static_cast<size_t>(i)];
    double r = kProgressWeight * ((before[static_cast<size_t>(i)] - goal).norm() - (p - goal).norm());
    double nearest_obstacle = std::numeric_limits<double>::infinity();
    for (const auto& o : obstacles_) nearest_obstacle = std::min(nearest_obstacle, (p - o).norm());
    if (nearest_obstacle < kObstaclePenaltyRadius) r -= kObstaclePenalty;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const double d = (pos[static_cast<size_t>(j)] - p).norm();
      if (d < penalty_distance) r -= options_.robot_penalty;
      if (d < contact_distance) r -= options_.contact_penalty, contact = true;
    }
    (*rewards)(i) = static_cast<float>(r);
    team += r;
    all_at_goal &= (p - goal).norm() < kGoalTolerance;
  }
  if (all_at_goal && options_.success_bonus != 0) {
    rewards->array() += static_cast<float>(options_.success_bonus / n);
    team += options_.success_bonus;
  }
  if (options_.team_reward) rewards->setConstant(static_cast<float>(team / n));
  info->team_reward = team;
  info->collisions = PairsCloserThan(pos, 2 * kRobotRadius + spec_.collision_margin);
  info->risky_pairs = PairsCloserThan(pos, 2 * kRobotRadius + spec_.risky_gap);
  info->success = all_at_goal;
  return all_at_goal || (contact && options_.contact_ends_episode);
}

namespace {

// Wheel speeds that turn a robot with heading `h` towards `want` and drive it
// at up to `speed` when roughly facing it, slowing within `slow_within` m of
// the target.
Eigen::Vector2f Steer(const Eigen::Vector2d& h, const Eigen::Vector2d& want, double slow_within, double turn_gain,
                      double speed = 1.0) {
  const double error = std::atan2(h.x() * want.y() - h.y() * want.x(), h.dot(want));
  const double forward = speed * std::clamp(want.norm() / slow_within, 0.0, 1.0) * std::max(0.0, std::cos(error));
  const double turn = std::clamp(error, -1.0, 1.0) * turn_gain;
  return {static_cast<float>(std::clamp(forward - turn, -1.0, 1.0)), static_cast<float>(std::clamp(forward + turn, -1.0, 1.0))};
}

}  // namespace

Eigen::MatrixXf FormationChangeTask::ScriptedActions(const World& world, const TaskPoints& points) const {
  Eigen::MatrixXf wheels(spec_.num_agents, 2);
  for (int i = 0; i < spec_.num_agents; ++i) {
    wheels.row(i) = Steer(world.Heading(i), Goal(points, i) - world.Position2(i), 0.1, 0.5).transpose();
  }
  return AsActions(wheels);
}

// Each robot drives counter-clockwise on its own circle (corners a little
// inside theirs, clear of the walls) and leaves it for its goal when it is
// nearly there. Every circle is driven at the outer one's angular speed, so
// the formation turns rigidly and every pair stays about as far apart as at
// the start (robots on the inner ring at full speed would overtake the outer
// ones 16 cm away, close to the risky gap).
Eigen::MatrixXf FormationChangeTask::DemonstrationActions(const World& world, const TaskPoints& points) const {
  const double scale = options_.arena_scale;
  Eigen::MatrixXf wheels(spec_.num_agents, 2);
  for (int i = 0; i < spec_.num_agents; ++i) {
    const Eigen::Vector2d p = world.Position2(i), goal = Goal(points, i);
    const double phi = std::atan2(p.y(), p.x());
    const double left = std::remainder(std::atan2(goal.y(), goal.x()) - phi - M_PI, 2 * M_PI) + M_PI;  // [0, 2π).
    Eigen::Vector2d want = goal - p;
    const double outer = 0.54 * scale;  // The corners' circle: clear of the walls.
    double speed = 1.0;
    if (left > 0.35 && want.norm() > 0.12 * scale) {
      const double radius = std::min(goal.norm(), outer);
      const Eigen::Vector2d outward(std::cos(phi), std::sin(phi));
      want = Eigen::Vector2d(-outward.y(), outward.x()) + 4.0 * (radius - p.norm()) * outward;
      speed = radius / outer;
    }
    wheels.row(i) = Steer(world.Heading(i), want, 0.05, 0.6, speed).transpose();
  }
  return AsActions(wheels);
}

Eigen::MatrixXf FormationChangeTask::AsActions(const Eigen::MatrixXf& wheels) const {
  if (spec_.action.num_actions == 0) return wheels;
  Eigen::MatrixXf indices(spec_.num_agents, 1);  // The nearest point of the wheel-speed grid.
  for (int i = 0; i < spec_.num_agents; ++i) {
    const int l = static_cast<int>(std::lround((wheels(i, 0) + 1.0) / 0.2));
    const int r = static_cast<int>(std::lround((wheels(i, 1) + 1.0) / 0.2));
    indices(i, 0) = static_cast<float>(l * kWheelLevels + r);
  }
  return indices;
}

}  // namespace pse::sim
