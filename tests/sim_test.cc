// The simulation: equivariance at level 0, exact save/restore, determinism.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <utility>

#include "core/error.h"
#include "sim/make_env.h"
#include "sim/tasks/formation_change.h"
#include "sim/transform_state.h"

namespace pse::sim {
namespace {

using symmetry::GroupElement;

const proto::Task kTasks[] = {proto::FORMATION_CHANGE, proto::NAVIGATION, proto::PREDATOR_PREY, proto::WILDLIFE};

std::string Name(proto::Task t) { return TaskName(t); }

// A state reached by a random policy from a seeded reset.
proto::SimStateData ReachableState(Env& env, std::mt19937_64& rng, uint64_t seed) {
  env.Reset(seed);
  const int steps = std::uniform_int_distribution<int>(0, env.episode_length() - 2)(rng);
  for (int t = 0; t < steps; ++t) env.Step(env.RandomActions(rng));
  return env.Save();
}

// Largest deviation between g·step(s, a) and step(g·s, g·a) over states,
// observations and rewards, with common random numbers: the twin takes the
// same draws carried through g (wildlife's poacher moves at every level).
double EquivarianceError(proto::Task task, EnvOptions options, const GroupElement& g, int samples, uint64_t seed) {
  auto t = MakeTask(task, options);
  Env roller(t, options), a(t, options), b(t, options);
  const TaskSpec& spec = roller.spec();
  std::mt19937_64 rng(seed);
  double worst = 0;
  for (int s = 0; s < samples; ++s) {
    const proto::SimStateData state = ReachableState(roller, rng, seed * 1000 + s);
    const Eigen::MatrixXf act = roller.RandomActions(rng);
    const uint64_t noise = rng();
    a.RestoreReseeded(state, noise);
    b.RestoreReseeded(TransformSimState(spec, g, state), noise);
    b.CarryNoiseThrough(&g);
    const StepResult ra = a.Step(act);
    const StepResult rb = b.Step(g.ApplyActions(spec.action, act));
    b.CarryNoiseThrough(nullptr);
    const Eigen::VectorXf gs = g.Apply(spec.state_layout, a.State());
    worst = std::max(worst, double((gs - b.State()).cwiseAbs().maxCoeff()));
    Eigen::MatrixXf go(spec.num_agents, spec.obs_dim);
    go = g.ApplyRows(spec.obs_layout, a.Observations());
    worst = std::max(worst, double((go - b.Observations()).cwiseAbs().maxCoeff()));
    for (int i = 0; i < spec.num_agents; ++i) {
      worst = std::max(worst, double(std::abs(ra.rewards(i) - rb.rewards(g.permutation()[static_cast<size_t>(i)]))));
    }
  }
  return worst;
}

TEST(SimTest, SpecsWithoutAWorldAreTheTasksOwn) {
  for (proto::Task task : {proto::NAVIGATION, proto::PREDATOR_PREY, proto::FORMATION_CHANGE, proto::WILDLIFE}) {
    for (bool discrete : {false, true}) {
      for (bool progress : {false, true}) {
        sim::EnvOptions o;
        o.discrete_wheels = discrete;
        o.state_episode_progress = progress;
        const sim::TaskSpec a = sim::MakeTaskSpec(task, o), b = sim::MakeTask(task, o)->spec();
        const std::string what = a.name + (discrete ? " discrete" : "") + (progress ? " progress" : "");
        EXPECT_EQ(a.name, b.name);
        EXPECT_EQ(a.num_agents, b.num_agents) << what;
        EXPECT_EQ(a.obs_dim, b.obs_dim) << what;
        EXPECT_EQ(a.state_dim, b.state_dim) << what;
        EXPECT_EQ(a.state_layout.size(), b.state_layout.size()) << what;
        EXPECT_EQ(a.action.dim, b.action.dim) << what;
        EXPECT_EQ(a.action.num_actions, b.action.num_actions) << what;
        EXPECT_EQ(a.action.reflection_map, b.action.reflection_map) << what;
        EXPECT_EQ(a.state_has_episode_progress, b.state_has_episode_progress) << what;
        EXPECT_EQ(a.agent_anchors.size(), b.agent_anchors.size()) << what;
        EXPECT_EQ(a.episode_length, b.episode_length) << what;
        EXPECT_EQ(a.robot_radius, b.robot_radius) << what;
      }
    }
  }
}

TEST(SimTest, LevelZeroIsExactlyEquivariantForEveryTaskAndElementOfD4) {
  for (proto::Task task : kTasks) {
    const int n = MakeTask(task)->spec().num_agents;
    uint64_t seed = 11;
    for (const GroupElement& g : symmetry::NonIdentityElements(true, n)) {
      const double err = EquivarianceError(task, EnvOptions{}, g, 100, ++seed);
      EXPECT_LE(err, 1e-5) << Name(task) << " " << g.Label();
      std::printf("%s, %s: largest deviation %.3g over 100 states\n", Name(task).c_str(), g.Label().c_str(), err);
    }
  }
}

// The wider formation-change observations (more robots, their velocities,
// the robot's own frame) keep their layouts true: still exactly equivariant.
TEST(SimTest, FormationChangeObservationOptionsStayEquivariant) {
  EnvOptions o;
  o.formation_change.observed_robots = 3;
  o.formation_change.observe_velocities = true;
  o.formation_change.observe_centre = true;
  for (auto [body, scale] : {std::pair{false, 1.0}, {true, 1.0}, {true, 5.0 / 3}}) {
    o.formation_change.body_frame = body;
    o.formation_change.arena_scale = scale;
    uint64_t seed = 40;
    for (const GroupElement& g : symmetry::NonIdentityElements(true, 8)) {
      EXPECT_LE(EquivarianceError(proto::FORMATION_CHANGE, o, g, 30, ++seed), 1e-5)
          << (body ? "body " : "arena ") << scale << " " << g.Label();
    }
    const TaskSpec a = MakeTaskSpec(proto::FORMATION_CHANGE, o), b = MakeTask(proto::FORMATION_CHANGE, o)->spec();
    EXPECT_EQ(a.obs_dim, b.obs_dim);
    EXPECT_EQ(a.episode_length, b.episode_length);
    EXPECT_DOUBLE_EQ(b.arena_half_size, FormationChangeTask::kArenaHalf * scale);
    EXPECT_NEAR(b.agent_anchors[0].norm(), FormationChangeTask::kFormationHalf * scale, 1e-12);
  }
  o.formation_change.arena_scale = 5.0 / 3;
  EXPECT_EQ(MakeTask(proto::FORMATION_CHANGE, o)->spec().episode_length, 333);
  const auto scaled = MakeTask(proto::FORMATION_CHANGE, o);
  EXPECT_NEAR(static_cast<const FormationChangeTask&>(*scaled).obstacles()[0].x(), 0.45, 1e-9);
}

TEST(SimTest, LevelZeroIsEquivariantUnderRotationWithAgentPermutation) {
  for (proto::Task task : kTasks) {
    const int n = MakeTask(task)->spec().num_agents;
    std::vector<int> perm(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) perm[static_cast<size_t>(i)] = (i + 1) % n;  // A cycle of all agents.
    EXPECT_LE(EquivarianceError(task, EnvOptions{}, GroupElement(1, perm), 30, 5), 1e-5) << Name(task);
    EXPECT_LE(EquivarianceError(task, EnvOptions{}, GroupElement(3, perm, true), 30, 6), 1e-5) << Name(task) << " flip";
  }
}

TEST(SimTest, SymmetryBreakingLevelsAreNotEquivariant) {
  for (proto::Task task : kTasks) {
    const int n = MakeTask(task)->spec().num_agents;
    EXPECT_GT(EquivarianceError(task, EnvOptions{8.0}, GroupElement::Rotation(1, n), 30, 3), 1e-3) << Name(task);
  }
}

TEST(SimTest, WindBreaksSymmetryForAnyTask) {
  EnvOptions options;
  options.wind_strength = 3.0;
  auto t = MakeTask(proto::NAVIGATION, options);
  Env a(t, options), b(t, options);
  std::mt19937_64 rng(1);
  const auto g = GroupElement::Rotation(1, 3);
  a.Reset(4);
  a.Step(a.RandomActions(rng));
  const auto state = a.Save();
  b.Restore(TransformSimState(a.spec(), g, state));
  const Eigen::MatrixXf act = a.RandomActions(rng);
  a.Step(act);
  b.Step(g.ApplyActions(a.spec().action, act));
  EXPECT_GT((g.Apply(a.spec().state_layout, a.State()) - b.State()).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(SimTest, SaveRestoreStepIsBitIdentical) {
  for (proto::Task task : kTasks) {
    for (double level : {0.0, 4.0}) {
      EnvOptions options;
      options.level = level;
      auto original = MakeEnv(task, options);
      std::mt19937_64 rng(21);
      ReachableState(*original, rng, 99);
      const proto::SimStateData saved = original->Save();
      std::vector<Eigen::MatrixXf> actions;
      for (int t = 0; t < 5; ++t) actions.push_back(original->RandomActions(rng));
      auto restored = MakeEnv(task, options);  // A fresh instance.
      restored->Restore(saved);
      for (const auto& act : actions) {
        const StepResult r1 = original->Step(act);
        const StepResult r2 = restored->Step(act);
        ASSERT_EQ(original->State(), restored->State()) << Name(task) << " level " << level;  // Bitwise.
        ASSERT_EQ(original->Observations(), restored->Observations());
        ASSERT_EQ(r1.rewards, r2.rewards);
        ASSERT_EQ(r1.done, r2.done);
        if (r1.done) break;
      }
      EXPECT_EQ(original->Save().SerializeAsString(), restored->Save().SerializeAsString());
    }
  }
}

// The states recorded for paired rollouts leave the random stream out: a
// fraction of the bytes, and restored with a noise seed they step as the
// full state restored and then reseeded does. Restore() refuses them.
TEST(SimTest, AStateSavedWithoutItsStreamRestoresReseeded) {
  for (proto::Task task : kTasks) {
    EnvOptions options;
    options.level = 2.0;
    auto original = MakeEnv(task, options);
    std::mt19937_64 rng(5);
    ReachableState(*original, rng, 17);
    const proto::SimStateData full = original->Save();
    const proto::SimStateData lean = original->Save(Env::RandomStream::kOmit);
    EXPECT_FALSE(lean.has_rng_state());
    EXPECT_LT(lean.ByteSizeLong() * 3, full.ByteSizeLong()) << Name(task);
    auto reseeded = MakeEnv(task, options), lean_reseeded = MakeEnv(task, options);
    reseeded->Restore(full);
    reseeded->ReseedNoise(77);
    lean_reseeded->RestoreReseeded(lean, 77);
    for (int t = 0; t < 5; ++t) {
      const Eigen::MatrixXf act = original->RandomActions(rng);
      const StepResult r1 = reseeded->Step(act), r2 = lean_reseeded->Step(act);
      ASSERT_EQ(reseeded->State(), lean_reseeded->State()) << Name(task);  // Bitwise.
      ASSERT_EQ(r1.rewards, r2.rewards);
      if (r1.done) break;
    }
    try {
      MakeEnv(task, options)->Restore(lean);
      ADD_FAILURE() << Name(task) << ": a state without its stream was restored as a full one";
    } catch (const pse::Error& e) {
      EXPECT_NE(std::string(e.what()).find("no random stream"), std::string::npos) << e.what();
    }
  }
}

TEST(SimTest, SameSeedSameEpisodeDifferentSeedDifferentEpisode) {
  for (proto::Task task : kTasks) {
    EnvOptions options;
    options.level = 2.0;
    auto a = MakeEnv(task, options), b = MakeEnv(task, options);
    a->Reset(5);
    b->Reset(5);
    std::mt19937_64 ra(1), rb(1);
    for (int t = 0; t < 20; ++t) {
      a->Step(a->RandomActions(ra));
      b->Step(b->RandomActions(rb));
    }
    EXPECT_EQ(a->State(), b->State()) << Name(task);
    auto c = MakeEnv(task, options);
    c->Reset(6);
    a->Reset(5);
    EXPECT_NE(a->State(), c->State()) << Name(task);
  }
}

TEST(SimTest, RobotsMoveByPhysicsNotTeleporting) {
  auto env = MakeEnv(proto::FORMATION_CHANGE, EnvOptions{});
  env->Reset(3);
  const Eigen::Vector2d start = env->world().Position2(0), heading = env->world().Heading(0);
  Eigen::MatrixXf forward = Eigen::MatrixXf::Ones(8, 2);
  env->Step(forward);
  const Eigen::Vector2d moved = env->world().Position2(0) - start;
  // Accelerating from rest with the velocity controller: less than full speed × 0.1 s, along the heading.
  EXPECT_GT(moved.dot(heading), 0.003);
  EXPECT_LT(moved.norm(), 0.15 * 0.1 + 1e-6);
}

// One world per run: the terrain comes from env.terrain_seed, not from the
// run's seed, so seeds of a run differ in their learning only.
TEST(SimTest, TerrainIsTheConfigsNotTheRunSeeds) {
  proto::ExperimentConfig config;
  config.set_level(2);
  config.set_seed(7);
  EXPECT_EQ(EnvOptionsFromConfig(config).terrain_seed, 1u);
  EXPECT_DOUBLE_EQ(EnvOptionsFromConfig(config).formation_change.robot_penalty, 0.35);
  auto seven = MakeEnv(proto::FORMATION_CHANGE, EnvOptionsFromConfig(config));
  config.set_seed(8);
  auto eight = MakeEnv(proto::FORMATION_CHANGE, EnvOptionsFromConfig(config));
  config.mutable_env()->set_terrain_seed(3);
  auto other = MakeEnv(proto::FORMATION_CHANGE, EnvOptionsFromConfig(config));
  EXPECT_EQ(seven->world().GroundHeight(0.2, 0.1), eight->world().GroundHeight(0.2, 0.1));
  EXPECT_NE(seven->world().GroundHeight(0.2, 0.1), other->world().GroundHeight(0.2, 0.1));
}

// Formation change's reward beyond the supplement's: robots closer than the
// risky gap pay robot_penalty each, and the step every robot reaches its goal
// pays success_bonus to the team.
TEST(SimTest, FormationChangeChargesRiskyNeighboursAndPaysTheTeamsSuccess) {
  EnvOptions plain, shaped;
  plain.formation_change.robot_penalty = 0;  // The supplement's reward: no term between robots.
  shaped.formation_change.robot_penalty = 0.35;
  shaped.formation_change.success_bonus = 8.0;
  auto a = MakeEnv(proto::FORMATION_CHANGE, plain), b = MakeEnv(proto::FORMATION_CHANGE, shaped);
  const double z = FormationChangeTask::kRobotRadius + 1e-3;
  const Eigen::MatrixXf still = Eigen::MatrixXf::Zero(8, 2);
  for (Env* env : {a.get(), b.get()}) {
    env->Reset(5);
    const Eigen::Vector2d p0 = env->world().Position2(0);
    // 3 cm between surfaces: risky (closer than 5 cm), not touching.
    env->mutable_world().Place(1, {p0.x(), p0.y() - 2 * FormationChangeTask::kRobotRadius - 0.03, z}, 0);
  }
  const StepResult ra = a->Step(still), rb = b->Step(still);
  EXPECT_GT(rb.info.risky_pairs, 0);
  EXPECT_NEAR(ra.rewards(0) - rb.rewards(0), 0.35, 1e-4);
  EXPECT_NEAR(ra.rewards(1) - rb.rewards(1), 0.35, 1e-4);
  for (int i = 2; i < 8; ++i) EXPECT_NEAR(ra.rewards(i), rb.rewards(i), 1e-5) << i;

  for (Env* env : {a.get(), b.get()}) {
    env->Reset(5);
    for (int i = 0; i < 8; ++i) env->mutable_world().Place(i, {env->points()(2 * i), env->points()(2 * i + 1), z}, 0);
  }
  const StepResult sa = a->Step(still), sb = b->Step(still);
  ASSERT_TRUE(sa.info.success && sb.info.success && sb.done && sb.terminal);
  EXPECT_NEAR(sb.info.team_reward - sa.info.team_reward, 8.0, 1e-6);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(sb.rewards(i) - sa.rewards(i), 1.0, 1e-5) << i;
}

// Training-only crash semantics and the wider observation: a contact ends the
// episode (terminal, unsolved) and costs contact_penalty; the observation
// grows by the observed robots' offsets and relative velocities.
TEST(SimTest, FormationChangeContactsCanEndTheEpisodeAndObservationsCanWiden) {
  EnvOptions crash;
  crash.formation_change.contact_penalty = 5.0;
  crash.formation_change.contact_ends_episode = true;
  crash.formation_change.observed_robots = 3;
  crash.formation_change.observe_velocities = true;
  crash.formation_change.body_frame = false;  // Offsets in the arena's axes.
  auto env = MakeEnv(proto::FORMATION_CHANGE, crash);
  EXPECT_EQ(env->spec().obs_dim, 2 * (3 + 3 + 3));
  env->Reset(5);
  const Eigen::Vector2d p0 = env->world().Position2(0);
  const double z = FormationChangeTask::kRobotRadius + 1e-3;
  env->mutable_world().Place(1, {p0.x(), p0.y() - 2 * FormationChangeTask::kRobotRadius - 0.002, z}, 0);
  const Eigen::MatrixXf obs = env->Observations();
  // Robot 0's nearest robot is robot 1, 2 mm beyond touching, straight below.
  EXPECT_NEAR(obs(0, 6), 0.0, 1e-6);
  EXPECT_NEAR(obs(0, 7), -2 * FormationChangeTask::kRobotRadius - 0.002, 1e-6);
  const StepResult r = env->Step(Eigen::MatrixXf::Zero(8, 2));
  EXPECT_GT(r.info.collisions, 0);
  EXPECT_TRUE(r.done && r.terminal && !r.info.success);
  EXPECT_LT(r.rewards(0), -4.0);
  EnvOptions bad;
  bad.formation_change.observed_robots = 8;
  EXPECT_THROW(MakeEnv(proto::FORMATION_CHANGE, bad), Error);
}

// With team_reward every robot gets the team's mean reward: the same team
// return, shared out equally, where robots otherwise earn their own.
TEST(SimTest, FormationChangeTeamRewardSharesTheTeamsReturnEqually) {
  EnvOptions own, team;
  own.formation_change.robot_penalty = team.formation_change.robot_penalty = 0.35;
  team.formation_change.team_reward = true;
  auto a = MakeEnv(proto::FORMATION_CHANGE, own), b = MakeEnv(proto::FORMATION_CHANGE, team);
  a->Reset(9);
  b->Reset(9);
  double spread = 0;
  for (int t = 0; t < 40; ++t) {
    const StepResult ra = a->Step(a->ScriptedActions()), rb = b->Step(b->ScriptedActions());
    ASSERT_NEAR(ra.info.team_reward, rb.info.team_reward, 1e-9) << "step " << t;
    EXPECT_NEAR(rb.rewards.sum(), ra.rewards.sum(), 1e-3) << "step " << t;
    EXPECT_EQ(rb.rewards.maxCoeff(), rb.rewards.minCoeff()) << "step " << t;
    spread = std::max(spread, static_cast<double>(ra.rewards.maxCoeff() - ra.rewards.minCoeff()));
  }
  EXPECT_GT(spread, 0.01);  // Robots' own rewards differ.
}

// What warm starts imitate: formation change's roundabout solves the task
// with no robot pair ever touching, where the straight path to the goal
// (ScriptedActions) drives them through each other in the centre. With
// observe_centre each observation carries the centre's offset in the robot's
// frame, after the goal's: what a policy needs to drive the roundabout.
TEST(SimTest, FormationChangeRoundaboutSolvesWithoutContactsWhereStraightPathsCollide) {
  EnvOptions o;
  o.formation_change.observe_centre = true;
  o.formation_change.body_frame = true;
  auto env = MakeEnv(proto::FORMATION_CHANGE, o);
  ASSERT_EQ(env->spec().obs_dim, 2 * 5);
  int straight_contacts = 0;
  for (uint64_t seed : {1000u, 1001u, 1002u}) {
    for (bool roundabout : {true, false}) {
      env->Reset(seed);
      StepResult r;
      int contacts = 0;
      for (int t = 0; t < env->episode_length() && !r.done; ++t) {
        r = env->Step(roundabout ? env->DemonstrationActions() : env->ScriptedActions());
        contacts += r.info.collisions;
      }
      if (roundabout) {
        EXPECT_TRUE(r.info.success) << "seed " << seed;
        EXPECT_EQ(contacts, 0) << "seed " << seed;
      } else {
        straight_contacts += contacts;
      }
    }
  }
  EXPECT_GT(straight_contacts, 0);
  env->Reset(5);
  const Eigen::MatrixXf obs = env->Observations();
  const Eigen::Vector2d p = env->world().Position2(3), h = env->world().Heading(3), centre = -p;
  EXPECT_NEAR(obs(3, 6), h.dot(centre), 1e-5);
  EXPECT_NEAR(obs(3, 7), h.x() * centre.y() - h.y() * centre.x(), 1e-5);
}

// MPE's point-mass update, v ← 0.75·v + F·dt (mass 1, dt 0.1): a force
// applied for one step from rest, then one coasting step.
TEST(SimTest, MpeTasksGainMpesVelocityPerStep) {
  struct Case {
    proto::Task task;
    double force;  // Of action 1 (+x): MPE's sensitivity (navigation) or accel² (predator-prey).
  };
  for (const Case& c : {Case{proto::NAVIGATION, 5.0}, Case{proto::PREDATOR_PREY, 9.0}}) {
    auto env = MakeEnv(c.task, EnvOptions{});
    env->Reset(1);
    Eigen::MatrixXf a = Eigen::MatrixXf::Zero(env->spec().num_agents, 1);
    a(0, 0) = 1;
    env->Step(a);
    const double v1 = std::min(c.force * 0.1, c.task == proto::PREDATOR_PREY ? 1.0 : 1e9);  // Predators: max speed 1.
    EXPECT_NEAR(env->world().Velocity2(0).x(), v1, 1e-4) << Name(c.task);
    EXPECT_NEAR(env->world().Velocity2(0).y(), 0.0, 1e-9) << Name(c.task);
    a(0, 0) = 0;
    env->Step(a);
    EXPECT_NEAR(env->world().Velocity2(0).x(), 0.75 * v1, 1e-3) << Name(c.task);
  }
}

TEST(SimTest, EpisodeProgressEndsTheStateAndLeavesTheRestAlone) {
  EnvOptions with;
  with.state_episode_progress = true;
  for (proto::Task task : kTasks) {
    auto bare = MakeEnv(task, EnvOptions{});
    auto timed = MakeEnv(task, with);
    ASSERT_EQ(timed->spec().state_dim, bare->spec().state_dim + 1) << Name(task);
    EXPECT_EQ(timed->spec().state_layout.shared.back(), symmetry::Slot::kScalar) << Name(task);
    bare->Reset(5);
    timed->Reset(5);
    std::mt19937_64 rng(1);
    for (int t = 0; t < 3; ++t) {
      const Eigen::MatrixXf a = bare->RandomActions(rng);
      bare->Step(a);
      timed->Step(a);
    }
    const Eigen::VectorXf s = timed->State();
    EXPECT_EQ(s.head(bare->spec().state_dim), bare->State()) << Name(task);
    EXPECT_FLOAT_EQ(s(s.size() - 1), 3.0f / static_cast<float>(timed->episode_length())) << Name(task);
    // A quarter turn leaves the progress where it is.
    const GroupElement g = GroupElement::Rotation(1, timed->spec().num_agents);
    EXPECT_EQ(g.Apply(timed->spec().state_layout, s)(s.size() - 1), s(s.size() - 1)) << Name(task);
  }
}

TEST(SimTest, ScriptedPolicyBeatsRandomOnNavigation) {
  auto env = MakeEnv(proto::NAVIGATION, EnvOptions{});
  std::mt19937_64 rng(2);
  double scripted = 0, random = 0;
  for (int e = 0; e < 10; ++e) {
    env->Reset(100 + e);
    for (int t = 0; t < env->episode_length(); ++t) scripted += env->Step(env->ScriptedActions()).info.team_reward;
    env->Reset(100 + e);
    for (int t = 0; t < env->episode_length(); ++t) random += env->Step(env->RandomActions(rng)).info.team_reward;
  }
  EXPECT_GT(scripted / 10, random / 10 + 30) << "scripted " << scripted / 10 << ", random " << random / 10;
  EXPECT_LT(random / 10, -75.0) << "below the MPE self-collision floor";
}

TEST(SimTest, DiscreteWheelVariantMapsIndicesToTheSpeedGrid) {
  EnvOptions options;
  options.discrete_wheels = true;
  auto env = MakeEnv(proto::FORMATION_CHANGE, options);
  EXPECT_EQ(env->spec().action.dim, 1);
  EXPECT_EQ(env->spec().action.num_actions, 121);
  EXPECT_EQ(FormationChangeTask::WheelsOfAction(0), Eigen::Vector2d(-1, -1));
  EXPECT_TRUE(FormationChangeTask::WheelsOfAction(120).isApprox(Eigen::Vector2d(1, 1)));
  EXPECT_TRUE(FormationChangeTask::WheelsOfAction(5 * 11 + 10).isApprox(Eigen::Vector2d(0, 1)));
  env->Reset(2);
  const Eigen::Vector2d start = env->world().Position2(0), heading = env->world().Heading(0);
  env->Step(Eigen::MatrixXf::Constant(8, 1, 120.f));  // Both wheels forward.
  EXPECT_GT((env->world().Position2(0) - start).dot(heading), 0.003);
  EXPECT_THROW(env->Step(Eigen::MatrixXf::Constant(8, 1, 121.f)), pse::Error);
  // Rotations leave body-frame actions alone, so the discrete variant is equivariant too.
  EXPECT_LE(EquivarianceError(proto::FORMATION_CHANGE, options, GroupElement::Rotation(1, 8), 10, 4), 1e-5);
}

TEST(SimTest, BadInputIsAClearError) {
  auto nav = MakeEnv(proto::NAVIGATION, EnvOptions{});
  EXPECT_THROW(nav->Step(Eigen::MatrixXf::Zero(2, 1)), pse::Error);                     // Wrong shape.
  EXPECT_THROW(nav->Step(Eigen::MatrixXf::Constant(3, 1, 5.0f)), pse::Error);           // Not an action index.
  EXPECT_THROW(nav->Step(Eigen::MatrixXf::Constant(3, 1, std::nanf(""))), pse::Error);  // NaN.
  auto fc = MakeEnv(proto::FORMATION_CHANGE, EnvOptions{});
  EXPECT_THROW(fc->Restore(nav->Save()), pse::Error);  // Another task's state.
  proto::SimStateData corrupt = fc->Save();
  corrupt.set_rng_state("not a random stream");
  EXPECT_THROW(fc->Restore(corrupt), pse::Error);
}

}  // namespace
}  // namespace pse::sim
