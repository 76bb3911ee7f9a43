#include "sim/tasks/mpe.h"
#include "sim/tasks/predator_prey.h"

namespace pse::sim {

using symmetry::Slot;

TaskSpec PredatorPreyTask::MakeSpec() {
  TaskSpec s;
  s.task = proto::PREDATOR_PREY;
  s.name = "predator_prey";
  s.num_agents = kPredators;
  s.num_robots = kPredators + 1;
  // Observation: own velocity, own position, obstacles (relative), other
  // predators (relative, nearest first), prey (relative), prey velocity.
  s.obs_layout.shared = symmetry::Repeat(Slot::kVec2, 2 + kObstacles + (kPredators - 1) + 2);
  s.obs_dim = s.obs_layout.size();
  // State: per predator position, velocity; prey position, velocity; obstacles.
  s.state_layout.agents = kPredators;
  s.state_layout.agent_block = symmetry::Repeat(Slot::kVec2, 2);
  s.state_layout.shared = symmetry::Repeat(Slot::kVec2, 2 + kObstacles);
  s.state_dim = s.state_layout.size();
  s.action = MpeDiscreteActions(kPredators);
  s.episode_length = 25;
  s.world.planar = true;
  s.arena_half_size = kWallAt;
  s.robot_radius = kPredatorRadius;
  s.breaking = SymmetryBreaking::kForceNoise;
  return s;
}

}  // namespace pse::sim
