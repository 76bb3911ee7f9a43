#include "core/error.h"
#include "sim/tasks/wildlife.h"

namespace pse::sim {

using symmetry::Slot;

TaskSpec WildlifeTask::MakeSpec(int grid_size, int drones) {
  if (grid_size < 3 || grid_size % 2 == 0) {
    throw Error("sim: wildlife needs an odd grid size ≥ 3 (rotations about the centre cell), got " +
                std::to_string(grid_size));
  }
  TaskSpec s;
  s.task = proto::WILDLIFE;
  s.name = "wildlife";
  s.num_agents = drones;
  s.num_robots = drones + 1;  // The poacher moves by itself.
  s.grid_world = true;
  s.grid_size = grid_size;
  const int image = 3 * grid_size;
  s.obs_layout.shared = {Slot::kSquareImage, Slot::kVec2};
  s.obs_layout.image_side = image;
  s.obs_dim = s.obs_layout.size();
  s.state_layout.agents = drones;
  s.state_layout.agent_block = s.obs_layout.shared;
  s.state_layout.image_side = image;
  s.state_dim = s.state_layout.size();
  s.points_layout.agents = drones;  // Each drone's cell, then the poacher's.
  s.points_layout.agent_block = {Slot::kVec2};
  s.points_layout.shared = {Slot::kVec2};
  s.action.kind = symmetry::ActionKind::kDiscreteDirections;
  s.action.agents = drones;
  s.action.dim = 1;
  s.action.num_actions = 5;  // Stay, +x, +y, −x, −y.
  s.action.quarter_turn_map = {0, 2, 3, 4, 1};
  s.action.reflection_map = {0, 1, 4, 3, 2};
  s.episode_length = 100;
  s.arena_half_size = (grid_size - 1) / 2.0;  // Cells; the centre cell is the origin.
  s.robot_radius = 0.5;
  return s;
}

}  // namespace pse::sim
