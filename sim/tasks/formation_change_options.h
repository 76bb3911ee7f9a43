// What formation change adds to the supplement's task (Eqs. 6-8: progress to
// the goal, 0.35 near an obstacle; the nearest obstacle, goal and robot
// observed). Defaults are proto/config.proto's FormationChangeConfig ones
// (tests/config_defaults_test.cc pins them); the supplement as written is
// robot_penalty 0 and body_frame false.
#pragma once

namespace pse::sim {

struct FormationChangeOptions {
  double robot_penalty = 0.35;     // Per robot, step and other robot closer than robot_penalty_gap.
  double robot_penalty_gap = 0.05;  // m between surfaces (the risky gap).
  double success_bonus = 0.0;  // Team reward, shared equally, on the step every robot is at its goal.
  int observed_robots = 1;          // Nearest robots in each observation, nearest first.
  bool observe_velocities = false;  // And each one's velocity relative to the observer's.
  bool body_frame = true;           // Offsets and velocities in the robot's frame (ahead, left).
  bool team_reward = false;         // Each robot is rewarded with the team's mean reward.
  bool observe_centre = false;      // The arena centre's offset too (where the robot is, as motion capture knows).
  double arena_scale = 1.0;         // Arena, formation and obstacle positions (episode as much longer).
  double contact_penalty = 0.0;     // Per robot and step touching another robot.
  bool contact_ends_episode = false;  // The first contact ends the episode (terminal, not solved).
};

}  // namespace pse::sim
