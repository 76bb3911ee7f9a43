#include "sim/tasks/navigation.h"

#include <cmath>
#include <limits>

#include "sim/geometry.h"
#include "sim/tasks/mpe.h"

namespace pse::sim {
namespace {

using symmetry::Slot;

constexpr double kAgentAccel = 5.0;      // MPE sensitivity with accel unset.
constexpr double kLandmarkSpread = 0.8;  // MPE simple_spread: landmarks at 0.8·U(−1, 1), agents at U(−1, 1).

}  // namespace

NavigationTask::NavigationTask(const NavigationOptions& options, int agents)
    : spec_(MakeSpec(agents)), options_(options) {}

void NavigationTask::Build(World& world) const {
  for (int i = 0; i < spec_.num_agents; ++i) {
    BodyOptions b;
    b.radius = kAgentRadius;
    b.mass = 1.0;
    b.friction = 0.0;
    b.linear_damping = MpeBulletDamping();
    world.AddBody(b);
  }
}

void NavigationTask::Reset(World& world, TaskPoints& points, std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < spec_.num_agents; ++i) {
    const double x = u(rng), y = u(rng);
    world.Place(i, {x, y, 0}, 0);
  }
  points.resize(2 * spec_.num_agents);
  for (int l = 0; l < 2 * spec_.num_agents; ++l) points(l) = kLandmarkSpread * u(rng);
}

void NavigationTask::ApplyActions(World& world, const TaskPoints&, const Eigen::MatrixXf& actions) const {
  for (int i = 0; i < spec_.num_agents; ++i) {
    world.SetForce(i, MpeActionForce(static_cast<int>(actions(i, 0)), kAgentAccel));
  }
}

void NavigationTask::Observe(const World& world, const TaskPoints& points, Eigen::MatrixXf* obs) const {
  const int n = spec_.num_agents;
  obs->resize(n, spec_.obs_dim);
  const auto pos = Positions(world, 0, n);
  for (int i = 0; i < n; ++i) {
    float row[64];
    int k = 0;
    Put2(world.Velocity2(i), row, k);
    Put2(pos[static_cast<size_t>(i)], row, k);
    for (int l = 0; l < n; ++l) Put2(Eigen::Vector2d(points(2 * l), points(2 * l + 1)) - pos[static_cast<size_t>(i)], row, k);
    for (int j : ByDistance(pos, pos[static_cast<size_t>(i)], i)) Put2(pos[static_cast<size_t>(j)] - pos[static_cast<size_t>(i)], row, k);
    obs->row(i) = Eigen::Map<Eigen::RowVectorXf>(row, k);
  }
}

void NavigationTask::State(const World& world, const TaskPoints& points, Eigen::VectorXf* state) const {
  state->resize(spec_.state_dim);
  int k = 0;
  for (int i = 0; i < spec_.num_agents; ++i) {
    Put2(world.Position2(i), state->data(), k);
    Put2(world.Velocity2(i), state->data(), k);
  }
  for (int l = 0; l < points.size(); ++l) (*state)(k++) = static_cast<float>(points(l));
}

bool NavigationTask::Rewards(const World& world, const TaskPoints& points, const std::vector<Eigen::Vector2d>&,
                             Eigen::VectorXf* rewards, StepInfo* info) const {
  const int n = spec_.num_agents;
  const auto pos = Positions(world, 0, n);
  double cover = 0;  // Σ over landmarks of the closest agent's distance.
  for (int l = 0; l < n; ++l) {
    const Eigen::Vector2d lm(points(2 * l), points(2 * l + 1));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : pos) best = std::min(best, (p - lm).norm());
    cover += best;
  }
  const double touch = 2 * kAgentRadius + spec_.collision_margin;
  const int pairs = PairsCloserThan(pos, touch);
  // Σ_i r_i with r_i = −cover − collisions of i; each pair counts for both agents.
  const double self = options_.mpe_self_collision ? n : 0;
  const double team = -n * cover - 2.0 * pairs - self;
  rewards->setConstant(n, static_cast<float>(team));  // MPE shared reward: every agent gets the sum.
  info->team_reward = team;
  info->collisions = pairs;
  return false;
}

Eigen::MatrixXf NavigationTask::ScriptedActions(const World& world, const TaskPoints& points) const {
  Eigen::MatrixXf a(spec_.num_agents, 1);
  for (int i = 0; i < spec_.num_agents; ++i) {  // Agent i heads for landmark i.
    const Eigen::Vector2d target(points(2 * i), points(2 * i + 1));
    a(i, 0) = static_cast<float>(MpeActionToward(target - world.Position2(i) - 0.3 * world.Velocity2(i), 0.05));
  }
  return a;
}

}  // namespace pse::sim
