#include "sim/tasks/predator_prey.h"

#include <cmath>

#include "sim/geometry.h"
#include "sim/arena.h"
#include "sim/tasks/mpe.h"

namespace pse::sim {
namespace {

using symmetry::Slot;

// MPE simple_tag constants.
// MPE scales a tag agent's action by its accel twice (environment.py's
// _set_action, then core.py's apply_action_force): the force is accel².
constexpr double kPredatorAccel = 3.0 * 3.0, kPredatorMaxSpeed = 1.0;
constexpr double kPreyRadius = 0.05, kPreyAccel = 4.0 * 4.0, kPreyMaxSpeed = 1.3;
constexpr double kObstacleRadius = 0.2;
constexpr double kCatchReward = 10.0;

}  // namespace

PredatorPreyTask::PredatorPreyTask() : spec_(MakeSpec()) {}

void PredatorPreyTask::Build(World& world) const {
  for (int i = 0; i < spec_.num_robots; ++i) {
    BodyOptions b;
    b.radius = i < kPredators ? kPredatorRadius : kPreyRadius;
    b.mass = 1.0;
    b.friction = 0.0;
    b.linear_damping = MpeBulletDamping();
    world.AddBody(b);
  }
  for (int j = 0; j < kObstacles; ++j) {
    BodyOptions b;
    b.radius = kObstacleRadius;
    b.mass = 0.0;
    b.friction = 0.0;
    world.AddBody(b);
  }
  AddSquareWalls(world, kWallAt);
}

void PredatorPreyTask::Reset(World& world, TaskPoints& points, std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> u(-1.0, 1.0), o(-0.8, 0.8);  // MPE: landmarks at 0.8·U(−1, 1).
  for (int i = 0; i < spec_.num_robots; ++i) {
    const double x = u(rng), y = u(rng);
    world.Place(i, {x, y, 0}, 0);
  }
  for (int j = 0; j < kObstacles; ++j) {
    const double x = o(rng), y = o(rng);
    world.Place(obstacle(j), {x, y, 0}, 0);
  }
  points.resize(0);
}

void PredatorPreyTask::ApplyActions(World& world, const TaskPoints&, const Eigen::MatrixXf& actions) const {
  for (int i = 0; i < kPredators; ++i) world.SetForce(i, MpeActionForce(static_cast<int>(actions(i, 0)), kPredatorAccel));
  // The scripted prey runs straight away from the nearest predator.
  const auto predators = Positions(world, 0, kPredators);
  const Eigen::Vector2d me = world.Position2(prey());
  const int nearest = ByDistance(predators, me).front();
  Eigen::Vector2d away = me - predators[static_cast<size_t>(nearest)];
  const double n = away.norm();
  world.SetForce(prey(), n > 0 ? Eigen::Vector2d(away / n * kPreyAccel * MpeForceGain()) : Eigen::Vector2d::Zero());
}

void PredatorPreyTask::AfterPhysics(World& world) const {
  for (int i = 0; i < kPredators; ++i) world.LimitSpeed(i, kPredatorMaxSpeed);
  world.LimitSpeed(prey(), kPreyMaxSpeed);
}

void PredatorPreyTask::Observe(const World& world, const TaskPoints&, Eigen::MatrixXf* obs) const {
  obs->resize(kPredators, spec_.obs_dim);
  const auto pos = Positions(world, 0, kPredators);
  const Eigen::Vector2d prey_pos = world.Position2(prey());
  for (int i = 0; i < kPredators; ++i) {
    const Eigen::Vector2d& p = pos[static_cast<size_t>(i)];
    float row[64];
    int k = 0;
    Put2(world.Velocity2(i), row, k);
    Put2(p, row, k);
    for (int j = 0; j < kObstacles; ++j) Put2(world.Position2(obstacle(j)) - p, row, k);
    for (int j : ByDistance(pos, p, i)) Put2(pos[static_cast<size_t>(j)] - p, row, k);
    Put2(prey_pos - p, row, k);
    Put2(world.Velocity2(prey()), row, k);
    obs->row(i) = Eigen::Map<Eigen::RowVectorXf>(row, k);
  }
}

void PredatorPreyTask::State(const World& world, const TaskPoints&, Eigen::VectorXf* state) const {
  state->resize(spec_.state_dim);
  int k = 0;
  for (int i = 0; i <= kPredators; ++i) {  // Predators, then the prey.
    Put2(world.Position2(i), state->data(), k);
    Put2(world.Velocity2(i), state->data(), k);
  }
  for (int j = 0; j < kObstacles; ++j) Put2(world.Position2(obstacle(j)), state->data(), k);
}

bool PredatorPreyTask::Rewards(const World& world, const TaskPoints&, const std::vector<Eigen::Vector2d>&,
                               Eigen::VectorXf* rewards, StepInfo* info) const {
  const Eigen::Vector2d prey_pos = world.Position2(prey());
  const double touch = kPredatorRadius + kPreyRadius + spec_.collision_margin;
  int catches = 0;
  for (int i = 0; i < kPredators; ++i) catches += (world.Position2(i) - prey_pos).norm() < touch ? 1 : 0;
  const double team = kCatchReward * catches;  // MPE: every predator gets the team's catches.
  rewards->setConstant(kPredators, static_cast<float>(team));
  info->team_reward = team;
  info->collisions = catches;
  return false;
}

Eigen::MatrixXf PredatorPreyTask::ScriptedActions(const World& world, const TaskPoints&) const {
  Eigen::MatrixXf a(kPredators, 1);
  const Eigen::Vector2d prey_pos = world.Position2(prey());
  for (int i = 0; i < kPredators; ++i) {
    a(i, 0) = static_cast<float>(MpeActionToward(prey_pos - world.Position2(i), 0.0));
  }
  return a;
}

}  // namespace pse::sim
