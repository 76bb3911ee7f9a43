#include "sim/task_specs.h"

#include <string>

#include "core/error.h"
#include "sim/tasks/formation_change.h"
#include "sim/tasks/navigation.h"
#include "sim/tasks/predator_prey.h"
#include "sim/tasks/wildlife.h"

namespace pse::sim {

TaskSpec MakeTaskSpec(proto::Task task, const EnvOptions& options) {
  TaskSpec spec;
  switch (task) {
    case proto::FORMATION_CHANGE: spec = FormationChangeTask::MakeSpec(8, options.discrete_wheels, options.formation_change); break;
    case proto::NAVIGATION: spec = NavigationTask::MakeSpec(); break;
    case proto::PREDATOR_PREY: spec = PredatorPreyTask::MakeSpec(); break;
    case proto::WILDLIFE: spec = WildlifeTask::MakeSpec(options.grid_size); break;
    default: throw Error("sim: no such task (" + std::to_string(static_cast<int>(task)) + ")");
  }
  if (options.state_episode_progress) AppendEpisodeProgress(&spec);
  return spec;
}

void AppendEpisodeProgress(TaskSpec* spec) {
  spec->state_layout.shared.push_back(symmetry::Slot::kScalar);
  spec->state_dim = spec->state_layout.size();
  spec->state_has_episode_progress = true;
}

EnvOptions EnvOptionsFromConfig(const proto::ExperimentConfig& config) {
  EnvOptions o;
  o.level = config.level();
  o.wind_strength = config.env().wind_strength();
  o.wind_scale = config.env().wind_scale();
  o.episode_length = static_cast<int>(config.env().episode_length());
  o.terrain_seed = config.env().terrain_seed();
  o.mpe_self_collision = config.env().mpe_self_collision();
  o.formation_change.robot_penalty = config.env().formation_change().robot_penalty();
  o.formation_change.success_bonus = config.env().formation_change().success_bonus();
  o.formation_change.robot_penalty_gap = config.env().formation_change().robot_penalty_gap();
  const proto::FormationChangeConfig& fc = config.env().formation_change();
  o.formation_change.observed_robots = static_cast<int>(fc.observed_robots());
  o.formation_change.observe_velocities = fc.observe_velocities();
  o.formation_change.body_frame = fc.body_frame();
  o.formation_change.observe_centre = fc.observe_centre();
  o.formation_change.team_reward = fc.team_reward();
  o.formation_change.arena_scale = fc.arena_scale();
  o.formation_change.contact_penalty = fc.contact_penalty();
  o.formation_change.contact_ends_episode = fc.contact_ends_episode();
  o.discrete_wheels = config.algorithm() == proto::QMIX;  // QMIX needs discrete actions.
  o.state_episode_progress = config.env().state_episode_progress();
  o.noise_bias = config.env().noise_bias();
  o.grid_size = static_cast<int>(config.env().grid_size());
  o.grid_slip = GridSlipOf(config.env().slip());
  return o;
}

GridSlip GridSlipOf(proto::EnvConfig::Slip slip) {
  return slip == proto::EnvConfig::DRIFT ? GridSlip::kDrift : GridSlip::kReplace;
}

}  // namespace pse::sim
