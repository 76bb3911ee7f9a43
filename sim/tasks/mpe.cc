#include "sim/tasks/mpe.h"

#include <cmath>

namespace pse::sim {

symmetry::ActionLayout MpeDiscreteActions(int agents) {
  symmetry::ActionLayout a;
  a.kind = symmetry::ActionKind::kDiscreteDirections;
  a.agents = agents;
  a.dim = 1;
  a.num_actions = 5;
  a.quarter_turn_map = {0, 3, 4, 2, 1};  // No-op, +x, −x, +y, −y.
  a.reflection_map = {0, 1, 2, 4, 3};    // y → −y swaps ±y.
  return a;
}

double MpeForceGain() {
  constexpr double kMpeDeltaV = 0.1;           // Per unit force per step (dt, mass 1).
  constexpr double kWorldDeltaV = 0.08900148;  // Measured: one 0.1 s step of 6 damped sub-steps.
  return kMpeDeltaV / kWorldDeltaV;
}

Eigen::Vector2d MpeActionForce(int action, double accel) {
  accel *= MpeForceGain();
  switch (action) {
    case 1: return {accel, 0};
    case 2: return {-accel, 0};
    case 3: return {0, accel};
    case 4: return {0, -accel};
    default: return {0, 0};
  }
}

double MpeBulletDamping() {
  constexpr double kMpeDamping = 0.25, kControlDt = 0.1;
  return 1.0 - std::pow(1.0 - kMpeDamping, 1.0 / kControlDt);
}

int MpeActionToward(const Eigen::Vector2d& d, double deadband) {
  if (d.norm() < deadband) return 0;
  if (std::abs(d.x()) >= std::abs(d.y())) return d.x() > 0 ? 1 : 2;
  return d.y() > 0 ? 3 : 4;
}

}  // namespace pse::sim
