// The options of an environment beyond its task: the symmetry-breaking level,
// wind, episode length, the terrain's seed and the tasks' own settings.
// Plain data, filled from a run's config (sim/task_specs.h); the defaults
// are the config's (tests/config_defaults_test.cc pins them).
#pragma once

#include <cstdint>

#include "sim/tasks/formation_change_options.h"

namespace pse::sim {

// Wildlife: what a slip does to a drone's move (env.slip).
enum class GridSlip {
  kReplace,  // The world's +x move instead of the chosen one.
  kDrift,    // The chosen move, then one cell more along +x.
};

struct EnvOptions {
  double level = 0.0;          // Symmetry-breaking intensity.
  double wind_strength = 0.0;  // N at the field's peak; 0 = no wind.
  double wind_scale = 1.0;     // m, spatial period of the wind.
  int episode_length = 0;      // 0 = the task's default.
  uint64_t terrain_seed = 1;   // The terrain is part of the environment, not the episode.
  bool mpe_self_collision = true;  // Navigation: count each agent colliding with itself (MPE quirk).
  FormationChangeOptions formation_change = {};  // Beyond the supplement's task.
  bool discrete_wheels = false;    // Formation change: 121 discrete wheel-speed pairs (value-based learners).
  bool state_episode_progress = false;  // Append t / T to the global state (tasks/episode_progress.h).
  double noise_bias = 1.0;  // Force-noise mean as a multiple of level (0: zero-mean, symmetric in distribution).
  int grid_size = 7;        // Wildlife: cells per side of the torus (odd); env.grid_size's default.
  GridSlip grid_slip = GridSlip::kReplace;  // Wildlife: env.slip.
};

}  // namespace pse::sim
