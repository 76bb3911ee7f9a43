#include "sim/tasks/mpe.h"
#include "sim/tasks/navigation.h"

namespace pse::sim {

using symmetry::Slot;

TaskSpec NavigationTask::MakeSpec(int agents) {
  TaskSpec s;
  s.task = proto::NAVIGATION;
  s.name = "navigation";
  s.num_agents = agents;
  s.num_robots = agents;
  // Observation: own velocity, own position, landmarks (relative, fixed order),
  // other agents (relative, nearest first).
  s.obs_layout.shared = symmetry::Repeat(Slot::kVec2, 2 + agents + (agents - 1));
  s.obs_dim = s.obs_layout.size();
  // State: per agent position and velocity; then landmark positions.
  s.state_layout.agents = agents;
  s.state_layout.agent_block = symmetry::Repeat(Slot::kVec2, 2);
  s.state_layout.shared = symmetry::Repeat(Slot::kVec2, agents);
  s.state_dim = s.state_layout.size();
  s.points_layout.shared = symmetry::Repeat(Slot::kVec2, agents);  // Landmarks.
  s.action = MpeDiscreteActions(agents);
  s.episode_length = 25;
  s.world.planar = true;
  s.arena_half_size = 1.0;
  s.robot_radius = kAgentRadius;
  s.breaking = SymmetryBreaking::kForceNoise;
  return s;
}

}  // namespace pse::sim
