// proto/config.proto is the one place a default lives. The option structs
// that mirror parts of it keep literal defaults so their headers read on
// their own; these tests pin every field their FromConfig fills to the
// config's default, so the two cannot drift. (LearnerGroupOptions is pinned
// in learner_group_test, which links LibTorch already.)
#include <gtest/gtest.h>

#include "actor/actor_loop.h"
#include "core/bus/participant.h"
#include "core/config/config.h"
#include "learner/pse/element_draw.h"
#include "rollout/policy_eval.h"
#include "rollout/symmetry_estimator.h"
#include "sim/task_specs.h"
#include "symmetry/schedule.h"

namespace pse {
namespace {

void ExpectSameEnv(const sim::EnvOptions& a, const sim::EnvOptions& b) {
  EXPECT_EQ(a.level, b.level);
  EXPECT_EQ(a.wind_strength, b.wind_strength);
  EXPECT_EQ(a.wind_scale, b.wind_scale);
  EXPECT_EQ(a.episode_length, b.episode_length);
  EXPECT_EQ(a.terrain_seed, b.terrain_seed);
  EXPECT_EQ(a.mpe_self_collision, b.mpe_self_collision);
  EXPECT_EQ(a.discrete_wheels, b.discrete_wheels);
  EXPECT_EQ(a.state_episode_progress, b.state_episode_progress);
  EXPECT_EQ(a.noise_bias, b.noise_bias);
  EXPECT_EQ(a.grid_size, b.grid_size);
  EXPECT_EQ(a.grid_slip, b.grid_slip);
  const sim::FormationChangeOptions &fa = a.formation_change, &fb = b.formation_change;
  EXPECT_EQ(fa.robot_penalty, fb.robot_penalty);
  EXPECT_EQ(fa.robot_penalty_gap, fb.robot_penalty_gap);
  EXPECT_EQ(fa.success_bonus, fb.success_bonus);
  EXPECT_EQ(fa.observed_robots, fb.observed_robots);
  EXPECT_EQ(fa.observe_velocities, fb.observe_velocities);
  EXPECT_EQ(fa.body_frame, fb.body_frame);
  EXPECT_EQ(fa.team_reward, fb.team_reward);
  EXPECT_EQ(fa.observe_centre, fb.observe_centre);
  EXPECT_EQ(fa.arena_scale, fb.arena_scale);
  EXPECT_EQ(fa.contact_penalty, fb.contact_penalty);
  EXPECT_EQ(fa.contact_ends_episode, fb.contact_ends_episode);
}

TEST(ConfigDefaultsTest, EnvironmentOptionsDefaultToTheConfigs) {
  ExpectSameEnv(sim::EnvOptions{}, sim::EnvOptionsFromConfig(config::DefaultConfig()));
}

TEST(ConfigDefaultsTest, ScheduleAndDrawDefaultToTheConfigs) {
  const symmetry::ScheduleParams plain, from = symmetry::ScheduleFromConfig(config::DefaultConfig());
  EXPECT_EQ(plain.variant, from.variant);
  EXPECT_EQ(plain.beta_augment, from.beta_augment);
  EXPECT_EQ(plain.beta_loss, from.beta_loss);
  EXPECT_EQ(plain.d_threshold, from.d_threshold);
  EXPECT_EQ(plain.se_coefficient, from.se_coefficient);
  EXPECT_EQ(plain.per_element, from.per_element);

  const learner::DrawParams draw, draw_from = learner::DrawParamsFromConfig(config::DefaultConfig());
  EXPECT_EQ(draw.by_lambda, draw_from.by_lambda);
  EXPECT_EQ(draw.copies, draw_from.copies);
}

TEST(ConfigDefaultsTest, ActorOptionsDefaultToTheConfigs) {
  const actor::ActorOptions plain, from = actor::ActorOptionsFromConfig(config::DefaultConfig());
  EXPECT_EQ(plain.run_id, from.run_id);
  EXPECT_EQ(plain.task, from.task);
  ExpectSameEnv(plain.env, from.env);
  EXPECT_EQ(plain.num_envs, from.num_envs);
  EXPECT_EQ(plain.chunk_steps, from.chunk_steps);
  EXPECT_EQ(plain.whole_episodes, from.whole_episodes);
  EXPECT_EQ(plain.seed, from.seed);
  EXPECT_EQ(plain.max_rounds_per_version, from.max_rounds_per_version);
  EXPECT_EQ(plain.sim_state_horizon, from.sim_state_horizon);
  proto::ExperimentConfig longer = config::DefaultConfig();
  longer.mutable_symmetry()->set_horizon(3);
  EXPECT_EQ(actor::ActorOptionsFromConfig(longer).sim_state_horizon, 3);  // Chunks keep the horizon's actions.
  EXPECT_EQ(plain.weights_gate.max_version_jump, from.weights_gate.max_version_jump);
  EXPECT_EQ(plain.weights_gate.max_clock_skew_ms, from.weights_gate.max_clock_skew_ms);
  EXPECT_EQ(plain.weights_gate.epoch_silence_ms, from.weights_gate.epoch_silence_ms);
}

TEST(ConfigDefaultsTest, EvaluationAndQuantifyOptionsDefaultToTheConfigs) {
  const rollout::EvalOptions plain, from = rollout::EvalOptionsFromConfig(config::DefaultConfig());
  EXPECT_EQ(plain.episodes, from.episodes);
  EXPECT_EQ(plain.seed, from.seed);
  EXPECT_EQ(plain.deterministic, from.deterministic);

  const rollout::QuantifyOptions q, q_from = rollout::QuantifyOptionsFromConfig(config::DefaultConfig());
  EXPECT_EQ(q.task, q_from.task);
  ExpectSameEnv(q.env, q_from.env);
  EXPECT_EQ(q.horizon, q_from.horizon);
  EXPECT_EQ(q.degree.quantity, q_from.degree.quantity);
  EXPECT_EQ(q.degree.noise, q_from.degree.noise);
  EXPECT_EQ(q.dihedral, q_from.dihedral);
  EXPECT_EQ(q.seed, q_from.seed);
  EXPECT_EQ(q.gamma, q_from.gamma);
  // Proposition 1's bound takes the discount the learner trains with.
  proto::ExperimentConfig offpolicy = config::DefaultConfig();
  offpolicy.set_algorithm(proto::QMIX);
  offpolicy.mutable_mappo()->set_gamma(0.9);
  offpolicy.mutable_off_policy()->set_gamma(0.95);
  EXPECT_EQ(rollout::QuantifyOptionsFromConfig(offpolicy).gamma, 0.95);
  offpolicy.set_algorithm(proto::MAPPO);
  EXPECT_EQ(rollout::QuantifyOptionsFromConfig(offpolicy).gamma, 0.9);
}

TEST(ConfigDefaultsTest, BusOptionsDefaultToTheConfigs) {
  const bus::BusOptions plain, from = bus::BusOptionsFromConfig(config::DefaultConfig(), "test");
  EXPECT_EQ(plain.domain_id, from.domain_id);
  EXPECT_EQ(plain.run_id, from.run_id);
  EXPECT_EQ(plain.stream_max_samples, from.stream_max_samples);
  EXPECT_EQ(plain.max_blocking, from.max_blocking);
  EXPECT_EQ(plain.security.has_value(), from.security.has_value());
}

}  // namespace
}  // namespace pse
