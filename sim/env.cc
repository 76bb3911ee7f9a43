#include "sim/env.h"

#include <cmath>

#include "core/error.h"
#include "core/random_text.h"
#include "sim/perlin.h"

namespace pse::sim {
namespace {

constexpr int kBodyScalars = 18;

// The ground of a task at a level: flat at level 0 (exact symmetry), Perlin
// terrain whose height grows with level otherwise.
GroundOptions MakeGround(const TaskSpec& spec, const EnvOptions& options) {
  GroundOptions ground;
  if (spec.world.planar) return ground;
  ground.kind = GroundOptions::Kind::kPlane;
  if (spec.breaking != SymmetryBreaking::kTerrain || options.level <= 0) return ground;
  ground.kind = GroundOptions::Kind::kHeightfield;
  ground.half_size = spec.arena_half_size + 0.2;
  ground.grid = 65;
  const Perlin2D perlin(options.terrain_seed);
  const double amplitude = spec.terrain_height_per_level * options.level;
  const double cell = 2 * ground.half_size / (ground.grid - 1);
  ground.heights.resize(static_cast<size_t>(ground.grid * ground.grid));
  for (int j = 0; j < ground.grid; ++j) {
    for (int i = 0; i < ground.grid; ++i) {
      const double x = -ground.half_size + i * cell, y = -ground.half_size + j * cell;
      ground.heights[static_cast<size_t>(j * ground.grid + i)] =
          static_cast<float>(amplitude * perlin.At(x / spec.terrain_feature_size, y / spec.terrain_feature_size));
    }
  }
  return ground;
}

}  // namespace

Env::Env(std::shared_ptr<const Task> task, const EnvOptions& options)
    : task_(std::move(task)),
      options_(options),
      episode_length_(options.episode_length > 0 ? options.episode_length : task_->spec().episode_length) {
  if (!(options_.level >= 0) || !std::isfinite(options_.level)) throw Error("sim: level must be ≥ 0");
  WorldOptions world = spec().world;
  world.ground = MakeGround(spec(), options_);
  world_ = std::make_unique<World>(world);
  task_->Build(*world_);
  if (spec().grid_world) {
    dynamic_layout_ = spec().points_layout;
  } else {
    dynamic_layout_.agents = spec().num_agents;
    dynamic_layout_.agent_block = symmetry::Repeat(symmetry::Slot::kVec2, 2);
    dynamic_layout_.shared = symmetry::Repeat(symmetry::Slot::kVec2, 2 * (spec().num_robots - spec().num_agents));
  }
  Reset(1);
}

void Env::Reset(uint64_t seed) {
  rng_.seed(seed);
  step_ = 0;
  task_->Reset(*world_, points_, rng_);
}

void Env::ApplyFields() {
  const TaskSpec& s = spec();
  const bool noise = s.breaking == SymmetryBreaking::kForceNoise && options_.level > 0;
  if (noise) {
    // Mean noise_bias·level along +x like a slope, variance level. Fresh
    // distributions per draw: no cached value outside rng_ (exact restore).
    noise_draws_.resize(static_cast<size_t>(s.num_robots));
    for (Eigen::Vector2d& z : noise_draws_) {
      z.x() = std::normal_distribution<double>(0.0, 1.0)(rng_);
      z.y() = std::normal_distribution<double>(0.0, 1.0)(rng_);
    }
  }
  for (int i = 0; i < s.num_robots; ++i) {
    Eigen::Vector2d f = Eigen::Vector2d::Zero();
    if (noise) {
      const double sd = std::sqrt(options_.level);
      f = Eigen::Vector2d(options_.noise_bias * options_.level, 0.0) + sd * NoiseDraw(i);
      f *= s.noise_force_scale;
    }
    if (options_.wind_strength > 0) {
      const Eigen::Vector2d p = world_->Position2(i);
      const double k = 2 * M_PI / options_.wind_scale;
      f += options_.wind_strength * Eigen::Vector2d(std::sin(k * p.y()), std::cos(k * p.x()));
    }
    if (!f.isZero()) world_->AddForce(i, f);
  }
}

Eigen::Vector2d Env::NoiseDraw(int robot) const {
  if (noise_carrier_ == nullptr) return noise_draws_[static_cast<size_t>(robot)];
  // Robot σ(i) takes g·z_i; scripted robots (beyond the agents) keep their index.
  int source = robot;
  const std::vector<int>& sigma = noise_carrier_->permutation();
  for (size_t i = 0; i < sigma.size(); ++i)
    if (sigma[i] == robot) source = static_cast<int>(i);
  return noise_carrier_->Transform2(noise_draws_[static_cast<size_t>(source)]);
}

StepResult Env::Step(const Eigen::MatrixXf& actions) {
  const TaskSpec& s = spec();
  if (actions.rows() != s.num_agents || actions.cols() != s.action.dim) {
    throw Error("sim: " + s.name + " takes actions of shape " + std::to_string(s.num_agents) + "×" +
                std::to_string(s.action.dim) + ", got " + std::to_string(actions.rows()) + "×" +
                std::to_string(actions.cols()));
  }
  if (!actions.allFinite()) throw Error("sim: " + s.name + " got a non-finite action");
  if (s.action.num_actions > 0) {  // Discrete: an index per agent.
    for (int i = 0; i < s.num_agents; ++i) {
      const float a = actions(i, 0);
      if (a < 0 || a >= s.action.num_actions || a != std::floor(a)) {
        throw Error("sim: " + s.name + " action " + std::to_string(a) + " is not an index in [0, " +
                    std::to_string(s.action.num_actions) + ")");
      }
    }
  }
  StepResult result;
  bool task_done = false;
  if (s.grid_world) {
    ++step_;
    task_done = task_->GridStep(points_, actions, options_.level, rng_, noise_carrier_, &result.rewards, &result.info);
  } else {
    before_.resize(static_cast<size_t>(s.num_robots));
    for (int i = 0; i < s.num_robots; ++i) before_[static_cast<size_t>(i)] = world_->Position2(i);
    task_->ApplyActions(*world_, points_, actions);
    ApplyFields();
    world_->Step();
    task_->AfterPhysics(*world_);
    ++step_;
    task_done = task_->Rewards(*world_, points_, before_, &result.rewards, &result.info);
  }
  result.done = task_done || step_ >= episode_length_;
  result.terminal = task_done;
  return result;
}

void Env::Observe(Eigen::MatrixXf* obs) const { task_->Observe(*world_, points_, obs); }

Eigen::MatrixXf Env::Observations() const {
  Eigen::MatrixXf obs;
  Observe(&obs);
  return obs;
}

void Env::State(Eigen::VectorXf* state) const {
  task_->State(*world_, points_, state);
  if (spec().state_has_episode_progress) {
    (*state)(state->size() - 1) = static_cast<float>(step_) / static_cast<float>(episode_length_);
  }
}

Eigen::VectorXf Env::State() const {
  Eigen::VectorXf state;
  State(&state);
  return state;
}

Eigen::VectorXf Env::DynamicState() const {
  if (spec().grid_world) return points_.cast<float>();
  Eigen::VectorXf s(4 * spec().num_robots);
  for (int i = 0; i < spec().num_robots; ++i) {
    const Eigen::Vector2d p = world_->Position2(i), v = world_->Velocity2(i);
    s.segment<4>(4 * i) << float(p.x()), float(p.y()), float(v.x()), float(v.y());
  }
  return s;
}

proto::SimStateData Env::Save(RandomStream stream) const {
  proto::SimStateData out;
  out.set_episode_step(static_cast<uint32_t>(step_));
  out.set_num_bodies(static_cast<uint32_t>(world_->num_bodies()));
  out.mutable_bodies()->Reserve(world_->num_bodies() * kBodyScalars);
  for (int b = 0; b < world_->num_bodies(); ++b) {
    const BodyState st = world_->GetState(b);
    for (float v : st.values) out.add_bodies(v);
  }
  for (int k = 0; k < points_.size(); ++k) out.add_points(points_(k));
  if (stream == RandomStream::kKeep) out.set_rng_state(RandomStateText(rng_));
  return out;
}

void Env::Restore(const proto::SimStateData& state) {
  if (!state.has_rng_state()) {
    throw Error("sim: saved state of " + spec().name +
                " has no random stream (recorded for a paired rollout, which reseeds it)");
  }
  std::mt19937_64 rng;
  RestoreRandomState(state.rng_state(), "sim: saved state of " + spec().name, &rng);
  RestoreAllButStream(state);
  rng_ = rng;
}

void Env::RestoreReseeded(const proto::SimStateData& state, uint64_t noise_seed) {
  RestoreAllButStream(state);
  rng_.seed(noise_seed);
}

void Env::RestoreAllButStream(const proto::SimStateData& state) {
  const int bodies = world_->num_bodies();
  if (static_cast<int>(state.num_bodies()) != bodies || state.bodies_size() != bodies * kBodyScalars ||
      state.points_size() != spec().points_layout.size()) {
    throw Error("sim: saved state does not fit " + spec().name + " (" + std::to_string(state.num_bodies()) +
                " bodies, " + std::to_string(state.points_size()) + " point values; expected " +
                std::to_string(bodies) + " and " + std::to_string(spec().points_layout.size()) + ")");
  }
  for (float v : state.bodies()) {
    if (!std::isfinite(v)) throw Error("sim: saved state of " + spec().name + " holds a non-finite value");
  }
  for (double v : state.points()) {
    if (!std::isfinite(v)) throw Error("sim: saved state of " + spec().name + " holds a non-finite task point");
  }
  {
    TaskPoints points(state.points_size());
    for (int k = 0; k < state.points_size(); ++k) points(k) = state.points(k);
    task_->CheckPoints(points);
  }
  for (int b = 0; b < bodies; ++b) {
    BodyState st;
    for (int k = 0; k < kBodyScalars; ++k) st.values[k] = state.bodies(b * kBodyScalars + k);
    world_->SetState(b, st);
  }
  points_.resize(state.points_size());
  for (int k = 0; k < state.points_size(); ++k) points_(k) = state.points(k);
  step_ = static_cast<int>(state.episode_step());
}

Eigen::MatrixXf Env::RandomActions(std::mt19937_64& rng) const {
  const TaskSpec& s = spec();
  Eigen::MatrixXf a(s.num_agents, s.action.dim);
  if (s.action.num_actions > 0) {
    std::uniform_int_distribution<int> pick(0, s.action.num_actions - 1);
    for (int i = 0; i < s.num_agents; ++i) a(i, 0) = static_cast<float>(pick(rng));
  } else {
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    for (int i = 0; i < a.size(); ++i) a.data()[i] = u(rng);
  }
  return a;
}

}  // namespace pse::sim
