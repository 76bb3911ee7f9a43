#include <cmath>
#include <string>

#include "core/error.h"
#include "sim/tasks/formation_change.h"

namespace pse::sim {

using symmetry::Slot;

TaskSpec FormationChangeTask::MakeSpec(int robots, bool discrete_wheels, const FormationChangeOptions& options) {
  const int observed_robots = options.observed_robots;
  if (robots < 8 || robots % 8 != 0) throw Error("formation change: robots must be a multiple of 8, got " + std::to_string(robots));
  if (observed_robots < 1 || observed_robots >= robots) {
    throw Error("formation change: observed robots must be in [1, " + std::to_string(robots - 1) + "], got " +
                std::to_string(observed_robots));
  }
  TaskSpec s;
  s.task = proto::FORMATION_CHANGE;
  s.name = "formation_change";
  s.num_agents = robots;
  s.num_robots = robots;
  // Observation (supplement §3): heading, nearest obstacle, own goal, nearest
  // robot (and the next nearest, `observed_robots` in all), then their
  // relative velocities if observed; with observe_centre the arena centre
  // between the goal and the robots. In the body frame an offset is (ahead,
  // left): unchanged by rotations, its left part negated by reflections.
  const int offsets = 2 + (options.observe_centre ? 1 : 0) + observed_robots * (options.observe_velocities ? 2 : 1);
  const std::vector<Slot> offset = options.body_frame ? std::vector<Slot>{Slot::kScalar, Slot::kPseudoScalar}
                                                      : std::vector<Slot>{Slot::kVec2};
  s.obs_layout.shared = {Slot::kVec2};  // The heading, in the arena's frame.
  for (int k = 0; k < offsets; ++k) s.obs_layout.shared.insert(s.obs_layout.shared.end(), offset.begin(), offset.end());
  s.obs_dim = s.obs_layout.size();
  // State per robot: position, velocity, heading, goal, yaw rate.
  s.state_layout.agents = robots;
  s.state_layout.agent_block = symmetry::Concat({symmetry::Repeat(Slot::kVec2, 4), {Slot::kPseudoScalar}});
  s.state_dim = s.state_layout.size();
  s.points_layout.agents = robots;  // Each robot's goal moves with it under permutations.
  s.points_layout.agent_block = {Slot::kVec2};
  s.action.kind = symmetry::ActionKind::kBodyFrame;  // Wheel speeds: unchanged by rotations.
  s.action.agents = robots;
  s.action.dim = discrete_wheels ? 1 : 2;
  s.action.num_actions = discrete_wheels ? kWheelLevels * kWheelLevels : 0;
  for (int a = 0; a < s.action.num_actions; ++a) {  // A reflection swaps the wheels: (l, r) → (r, l).
    s.action.reflection_map.push_back((a % kWheelLevels) * kWheelLevels + a / kWheelLevels);
  }
  if (!(options.arena_scale >= 0.5 && options.arena_scale <= 4)) {
    throw Error("formation change: arena_scale must be in [0.5, 4], got " + std::to_string(options.arena_scale));
  }
  const double scale = options.arena_scale;
  s.episode_length = static_cast<int>(std::lround(200 * scale));
  s.world.planar = false;
  s.arena_half_size = kArenaHalf * scale;
  s.robot_radius = kRobotRadius;
  s.risky_gap = kRiskyGap;
  s.breaking = SymmetryBreaking::kTerrain;
  s.terrain_height_per_level = 0.005;
  s.terrain_feature_size = 0.3;

  // Robots on the perimeter of a square, rings of 8 (corners and edge midpoints),
  // counter-clockwise; the set is C4-symmetric.
  for (int ring = 0; ring < robots / 8; ++ring) {
    const double half = (kFormationHalf - 0.09 * ring) * scale;
    for (int k = 0; k < 8; ++k) {
      const double a = k * M_PI / 4;
      const double c = std::round(std::cos(a)), sn = std::round(std::sin(a));
      s.agent_anchors.emplace_back(half * c, half * sn);
    }
  }
  // Robot i always starts at slot i (agent_anchors) and drives to the opposite one.
  return s;
}

}  // namespace pse::sim
