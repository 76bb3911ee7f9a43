// The wildlife grid world's rules, as ../shared/wildlife.md §1 restates the
// released environment: traps, collisions, the unwrapped adjacency, the two
// slip models of the symmetry-breaking level (+x instead, +x on top), the
// egocentric images, and the random-policy return the published curves start
// from.
#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "rollout/policy_eval.h"
#include "sim/make_env.h"
#include "sim/transform_state.h"

namespace pse::sim {
namespace {

struct Cells {
  std::vector<Eigen::Vector2i> drones;
  Eigen::Vector2i poacher;
};

EnvOptions Grid(int size, double level = 0) {
  EnvOptions o;
  o.grid_size = size;
  o.level = level;
  return o;
}

// Puts the drones and the poacher on the given centred cells.
void Place(Env& env, const Cells& cells) {
  proto::SimStateData s = env.Save();
  s.clear_points();
  for (const Eigen::Vector2i& d : cells.drones) {
    s.add_points(d.x());
    s.add_points(d.y());
  }
  s.add_points(cells.poacher.x());
  s.add_points(cells.poacher.y());
  env.Restore(s);
}

Eigen::Vector2i Drone(const Env& env, int i) {
  const Eigen::VectorXf p = env.DynamicState();
  return {static_cast<int>(p(2 * i)), static_cast<int>(p(2 * i + 1))};
}

Eigen::MatrixXf Actions(std::vector<int> a) {
  Eigen::MatrixXf m(static_cast<int>(a.size()), 1);
  for (size_t i = 0; i < a.size(); ++i) m(static_cast<int>(i), 0) = static_cast<float>(a[i]);
  return m;
}

enum { kStay = 0, kPlusX = 1, kPlusY = 2, kMinusX = 3, kMinusY = 4 };

TEST(WildlifeTest, ALanderAndAnAssistantTrapThePoacherAndEndTheEpisode) {
  auto env = MakeEnv(proto::WILDLIFE, Grid(7));
  // A seed whose poacher moves away: the trap is judged where it was seen.
  StepResult r;
  bool poacher_moved = false;
  for (uint64_t seed = 0; seed < 50 && !poacher_moved; ++seed) {
    Place(*env, {{{1, 0}, {0, 2}, {-3, -3}}, {0, 0}});
    env->ReseedNoise(seed);
    r = env->Step(Actions({kMinusX, kMinusY, kStay}));
    poacher_moved = env->DynamicState().tail<2>() != Eigen::Vector2f(0, 0);
  }
  ASSERT_TRUE(poacher_moved);
  EXPECT_TRUE(r.done);
  EXPECT_TRUE(r.terminal);
  EXPECT_TRUE(r.info.success);
  // −0.05 per step, +1 for the lander and +1 for its one assistant; all drones get the team sum.
  EXPECT_FLOAT_EQ(r.rewards(0), 1.95f);
  EXPECT_EQ(r.rewards(0), r.rewards(2));
  EXPECT_DOUBLE_EQ(r.info.team_reward, -0.05 + 2);
}

TEST(WildlifeTest, TwoAssistantsEarnThree) {
  auto env = MakeEnv(proto::WILDLIFE, Grid(7));
  Place(*env, {{{0, 0}, {0, 1}, {-1, 0}}, {0, 0}});  // Lander already on the poacher's cell.
  EXPECT_NEAR(env->Step(Actions({kStay, kStay, kStay})).info.team_reward, -0.05 + 3, 1e-12);
}

TEST(WildlifeTest, ALanderAloneIsNoTrap) {
  auto env = MakeEnv(proto::WILDLIFE, Grid(7));
  Place(*env, {{{1, 0}, {3, 3}, {-3, -3}}, {0, 0}});
  const StepResult r = env->Step(Actions({kMinusX, kStay, kStay}));
  EXPECT_FALSE(r.done);
  EXPECT_NEAR(r.info.team_reward, -0.05, 1e-12);
}

TEST(WildlifeTest, DronesMeetingOnACellAllStayWhereTheyWere) {
  auto env = MakeEnv(proto::WILDLIFE, Grid(7));
  Place(*env, {{{1, 0}, {-1, 0}, {3, 3}}, {-3, 3}});
  const StepResult r = env->Step(Actions({kMinusX, kPlusX, kPlusY}));
  EXPECT_EQ(r.info.collisions, 2);
  EXPECT_EQ(Drone(*env, 0), Eigen::Vector2i(1, 0));
  EXPECT_EQ(Drone(*env, 1), Eigen::Vector2i(-1, 0));
  EXPECT_EQ(Drone(*env, 2), Eigen::Vector2i(3, -3));  // Moved +y and wrapped around the torus.
  // Colliders do not assist: drone 1 stays beside the poacher but drone 2
  // bumped into it, so the lander has no partner.
  Place(*env, {{{1, 0}, {0, 1}, {0, 2}}, {0, 0}});
  const StepResult bumped = env->Step(Actions({kMinusX, kStay, kMinusY}));
  EXPECT_EQ(bumped.info.collisions, 2);
  EXPECT_FALSE(bumped.info.success);
}

TEST(WildlifeTest, TwoDronesOnThePoachersCellAreNoLander) {
  // Drones 0 and 2 bump and go back, drone 0 onto the poacher's cell, which
  // drone 1 enters too: no re-check after reverting, and two drones there
  // make no lander.
  auto env = MakeEnv(proto::WILDLIFE, Grid(7));
  Place(*env, {{{0, 0}, {0, 1}, {2, 0}}, {0, 0}});
  const StepResult r = env->Step(Actions({kPlusX, kMinusY, kMinusX}));
  EXPECT_EQ(r.info.collisions, 2);
  EXPECT_EQ(Drone(*env, 0), Eigen::Vector2i(0, 0));
  EXPECT_EQ(Drone(*env, 1), Eigen::Vector2i(0, 0));
  EXPECT_FALSE(r.info.success);
}

// A paired rollout's twin relabelled by σ takes drone i's slip draw for drone
// σ(i): with the draws carried, a pure relabelling is exact at any level,
// and only carried the right way round.
TEST(WildlifeTest, CarriedSlipDrawsFollowTheAgentPermutation) {
  const EnvOptions options = Grid(5, 4.0);
  auto roller = MakeEnv(proto::WILDLIFE, options), a = MakeEnv(proto::WILDLIFE, options),
       b = MakeEnv(proto::WILDLIFE, options);
  const symmetry::GroupElement g(0, {1, 2, 0});
  const symmetry::GroupElement wrong = g.Inverse();
  std::mt19937_64 rng(3);
  int differing_when_wrong = 0;
  for (int s = 0; s < 100; ++s) {
    roller->Reset(static_cast<uint64_t>(s));
    const proto::SimStateData state = roller->Save();
    const Eigen::MatrixXf act = roller->RandomActions(rng);
    for (const symmetry::GroupElement* carried : {&g, &wrong}) {
      a->Restore(state);
      b->Restore(TransformSimState(a->spec(), g, state));
      a->ReseedNoise(static_cast<uint64_t>(s) + 7);
      b->ReseedNoise(static_cast<uint64_t>(s) + 7);
      b->CarryNoiseThrough(carried);
      a->Step(act);
      b->Step(g.ApplyActions(a->spec().action, act));
      b->CarryNoiseThrough(nullptr);
      const Eigen::VectorXf expected = g.Apply(a->dynamic_layout(), a->DynamicState());
      if (carried == &g) {
        ASSERT_EQ(expected, b->DynamicState()) << "state " << s;
      } else {
        differing_when_wrong += expected != b->DynamicState();
      }
    }
  }
  EXPECT_GT(differing_when_wrong, 10);
}

TEST(WildlifeTest, AdjacencyToThePoacherIsNotWrapped) {
  // The reference judges "beside" by plain |dx| + |dy| although moves wrap:
  // across the torus' seam a drone one move away does not assist.
  auto env = MakeEnv(proto::WILDLIFE, Grid(7));
  Place(*env, {{{-3, 0}, {3, 0}, {0, 0}}, {-3, 0}});
  EXPECT_FALSE(env->Step(Actions({kStay, kStay, kStay})).info.success);
  Place(*env, {{{-3, 0}, {-2, 0}, {0, 0}}, {-3, 0}});
  EXPECT_TRUE(env->Step(Actions({kStay, kStay, kStay})).info.success);
}

TEST(WildlifeTest, ThePoacherStaysAFifthOfTheTimeAndOtherwiseMovesOneCell) {
  auto env = MakeEnv(proto::WILDLIFE, Grid(7));
  int stays = 0, trials = 4000;
  for (int t = 0; t < trials; ++t) {
    env->Reset(static_cast<uint64_t>(t));
    const Eigen::VectorXf before = env->DynamicState();
    env->Step(Actions({kStay, kStay, kStay}));
    const Eigen::VectorXf after = env->DynamicState();
    const Eigen::Vector2f move = after.tail<2>() - before.tail<2>();
    const float steps = std::abs(move.x()) + std::abs(move.y());
    EXPECT_TRUE(steps == 0 || steps == 1 || steps == 6) << move.transpose();  // 6: wrapped.
    stays += steps == 0;
  }
  EXPECT_NEAR(stays / double(trials), 0.2, 0.03);
}

TEST(WildlifeTest, AReplacingSlipTakesThePlusXMoveInsteadOfTheChosenOne) {
  // Level 10: every drone slips (the default slip): each takes +x, whatever it chose.
  auto env = MakeEnv(proto::WILDLIFE, Grid(7, 10.0));
  Place(*env, {{{0, 0}, {2, 2}, {-2, -2}}, {3, -3}});
  env->Step(Actions({kStay, kPlusY, kMinusX}));
  EXPECT_EQ(Drone(*env, 0), Eigen::Vector2i(1, 0));
  EXPECT_EQ(Drone(*env, 1), Eigen::Vector2i(3, 2));
  EXPECT_EQ(Drone(*env, 2), Eigen::Vector2i(-1, -2));
  Place(*env, {{{3, 0}, {2, 2}, {-2, -2}}, {0, -3}});
  env->Step(Actions({kPlusX, kStay, kStay}));
  EXPECT_EQ(Drone(*env, 0), Eigen::Vector2i(-3, 0));  // Across the seam, as any move.
}

// The slip's +x belongs to the world: in a paired rollout's rotated twin a
// slipping drone still moves +x, not g(+x), which is how the level breaks
// the symmetry D measures.
TEST(WildlifeTest, ATwinsSlipsGoAlongTheWorldsPlusX) {
  const EnvOptions options = Grid(7, 10.0);  // Every drone slips.
  auto a = MakeEnv(proto::WILDLIFE, options), b = MakeEnv(proto::WILDLIFE, options);
  Place(*a, {{{0, 0}, {2, 1}, {-2, -1}}, {3, -3}});
  const symmetry::GroupElement quarter_turn(1, {0, 1, 2});
  b->Restore(TransformSimState(a->spec(), quarter_turn, a->Save()));
  std::vector<Eigen::Vector2i> twin_before;
  for (int i = 0; i < 3; ++i) twin_before.push_back(Drone(*b, i));
  ASSERT_EQ(twin_before[1], Eigen::Vector2i(-1, 2));  // (x, y) → (−y, x).
  a->ReseedNoise(5);
  b->ReseedNoise(5);
  b->CarryNoiseThrough(&quarter_turn);
  const Eigen::MatrixXf act = Actions({kPlusY, kStay, kMinusX});
  a->Step(act);
  b->Step(quarter_turn.ApplyActions(a->spec().action, act));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(Drone(*a, i).x(), (i == 0 ? 0 : (i == 1 ? 2 : -2)) + 1) << "drone " << i;
    EXPECT_EQ(Drone(*b, i), twin_before[static_cast<size_t>(i)] + Eigen::Vector2i(1, 0)) << "twin drone " << i;
  }
}

TEST(WildlifeTest, ADriftingSlipAddsAPlusXStepToTheChosenMove) {
  EnvOptions options = Grid(7, 10.0);
  options.grid_slip = GridSlip::kDrift;
  auto env = MakeEnv(proto::WILDLIFE, options);
  Place(*env, {{{0, 0}, {2, 2}, {-2, -2}}, {3, -3}});
  env->Step(Actions({kStay, kPlusY, kMinusX}));
  EXPECT_EQ(Drone(*env, 0), Eigen::Vector2i(1, 0));
  EXPECT_EQ(Drone(*env, 1), Eigen::Vector2i(3, 3));
  EXPECT_EQ(Drone(*env, 2), Eigen::Vector2i(-2, -2));
}

TEST(WildlifeTest, SlipsComeWithProbabilityATenthOfTheLevel) {
  for (GridSlip slip : {GridSlip::kReplace, GridSlip::kDrift}) {
    EnvOptions options = Grid(7, 4.0);
    options.grid_slip = slip;
    auto noisy = MakeEnv(proto::WILDLIFE, options);
    int slips = 0, moves = 0;
    for (int t = 0; t < 1000; ++t) {
      Place(*noisy, {{{0, 0}, {2, 2}, {-2, -2}}, {3, -3}});
      noisy->ReseedNoise(static_cast<uint64_t>(t));
      noisy->Step(Actions({kStay, kStay, kStay}));  // A stay that slips lands on +x under either model.
      for (int i = 0; i < 3; ++i) slips += Drone(*noisy, i).x() != (i == 0 ? 0 : (i == 1 ? 2 : -2));
      moves += 3;
    }
    EXPECT_NEAR(slips / double(moves), 0.4, 0.04);
  }
}

TEST(WildlifeTest, EachDroneSeesItselfAtTheCentreAndThePoacherAtItsToroidalOffset) {
  auto env = MakeEnv(proto::WILDLIFE, Grid(5));
  const int side = 15, m = 2;
  ASSERT_EQ(env->spec().obs_dim, side * side + 2);
  Place(*env, {{{0, 0}, {2, 0}, {-1, 1}}, {-2, -1}});
  const Eigen::MatrixXf obs = env->Observations();
  auto pixel = [&](int drone, int r, int c) { return obs(drone, r * side + c); };
  auto block_sum = [&](int drone, int cx, int cy) {
    float s = 0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s += pixel(drone, 3 * cx + r, 3 * cy + c);
    return s;
  };
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(obs.row(d).head(side * side).sum(), 10.0f);  // A "+" and an "×": 5 pixels each.
    EXPECT_EQ(pixel(d, 3 * m + 1, 3 * m), 1.0f);            // The "+" arm at the centre block.
  }
  // Drone 0 at the origin: the poacher at (−2, −1), block (0, 1), corners lit.
  EXPECT_EQ(block_sum(0, m - 2, m - 1), 5.0f);
  EXPECT_EQ(pixel(0, 3 * (m - 2), 3 * (m - 1)), 1.0f);
  // Drone 1 at (2, 0): (−2 − 2) wraps to +1 on the 5-torus.
  EXPECT_EQ(block_sum(1, m + 1, m - 1), 5.0f);
  EXPECT_EQ(obs(1, side * side), 2.0f);
  EXPECT_EQ(obs(1, side * side + 1), 0.0f);
  // The global state is every drone's observation in turn.
  const Eigen::VectorXf state = env->State();
  ASSERT_EQ(state.size(), 3 * obs.cols());
  for (int d = 0; d < 3; ++d) EXPECT_EQ(state.segment(d * obs.cols(), obs.cols()), obs.row(d).transpose());
}

// The published curves start near 0 on 5×5 (../shared/wildlife.md §4): a
// random policy traps the poacher in most episodes there, rarely on 7×7.
TEST(WildlifeTest, RandomPolicyReturnsMatchTheReferenceRules) {
  rollout::EvalOptions options;
  options.episodes = 400;
  options.seed = 3;
  const rollout::EvalResult five = rollout::EvaluateRandomPolicy(proto::WILDLIFE, Grid(5), options);
  const rollout::EvalResult seven = rollout::EvaluateRandomPolicy(proto::WILDLIFE, Grid(7), options);
  std::printf("random policy: 5×5 %.3f (trapped %.2f), 7×7 %.3f (trapped %.2f)\n", five.mean_return, five.success_rate,
              seven.mean_return, seven.success_rate);
  EXPECT_NEAR(five.mean_return, -0.1, 0.4);
  EXPECT_GT(five.success_rate, 0.8);
  EXPECT_NEAR(seven.mean_return, -2.8, 0.6);
  EXPECT_LT(seven.success_rate, five.success_rate);
}

TEST(WildlifeTest, BadGridsAndStatesAreClearErrors) {
  EXPECT_THROW(MakeEnv(proto::WILDLIFE, Grid(6)), pse::Error);
  EXPECT_THROW(MakeEnv(proto::WILDLIFE, Grid(1)), pse::Error);
  auto env = MakeEnv(proto::WILDLIFE, Grid(5));
  EXPECT_THROW(Place(*env, {{{3, 0}, {0, 0}, {1, 1}}, {0, 1}}), pse::Error);  // Off the 5×5 grid.
  proto::SimStateData s = env->Save();
  s.set_points(0, 0.5);
  EXPECT_THROW(env->Restore(s), pse::Error);  // Not a cell.
  auto nav = MakeEnv(proto::NAVIGATION, EnvOptions{});
  EXPECT_THROW(env->Restore(nav->Save()), pse::Error);
}

}  // namespace
}  // namespace pse::sim
