// What the MPE-derived tasks share: MPE's discrete actions and damping.
#pragma once

#include <Eigen/Core>

#include "symmetry/layout.h"

namespace pse::sim {

// MPE's five discrete actions: no-op, +x, −x, +y, −y; +90° maps them by [0,3,4,2,1].
symmetry::ActionLayout MpeDiscreteActions(int agents);

// The force of an MPE discrete action with sensitivity `accel` (mass 1),
// scaled by MpeForceGain() so that the body gains MPE's velocity per step.
Eigen::Vector2d MpeActionForce(int action, double accel);

// MPE integrates v ← (1 − 0.25)·v + F·dt once per 0.1 s step; our world damps
// and integrates continuously over its sub-steps, so a force held for one step
// adds only 0.0890·F to the velocity instead of 0.1·F. This gain restores
// MPE's velocity change per step (sim_test checks it against MPE's update).
double MpeForceGain();

// Bullet's linear damping d acts as v·(1−d)^dt; this is the d for which a
// 0.1 s control step keeps MPE's v·(1 − 0.25).
double MpeBulletDamping();

// The discrete action that best moves along `direction` (no-op when shorter than `deadband`).
int MpeActionToward(const Eigen::Vector2d& direction, double deadband);

}  // namespace pse::sim
