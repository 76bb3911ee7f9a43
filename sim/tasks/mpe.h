// What the MPE-derived tasks share: MPE's discrete actions and damping.
#pragma once

#include <Eigen/Core>

#include "symmetry/layout.h"

namespace pse::sim {

// MPE's five discrete actions: no-op, +x, −x, +y, −y; +90° maps them by [0,3,4,2,1].
symmetry::ActionLayout MpeDiscreteActions(int agents);

// The force of an MPE discrete action with sensitivity `accel` (mass 1).
Eigen::Vector2d MpeActionForce(int action, double accel);

// Bullet's linear damping d acts as v·(1−d)^dt; this is the d for which a
// 0.1 s control step keeps MPE's v·(1 − 0.25).
double MpeBulletDamping();

// The discrete action that best moves along `direction` (no-op when shorter than `deadband`).
int MpeActionToward(const Eigen::Vector2d& direction, double deadband);

}  // namespace pse::sim
