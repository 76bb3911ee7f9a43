// The quantifier service: replays (s, a) pairs taken from the trajectory
// stream (each chunk carries its environment's saved state) in its own
// simulations, against (g·s, g·a) for every non-identity rotation; keeps a
// window of D values per rotation with ε and δ; and publishes
// SymmetryEstimate with λ1, λ2 at the learner's current iteration (read from
// the weights topic) every symmetry.publish_period_s.
#pragma once

#include "core/service.h"

namespace pse::quantifier {

void RunQuantifierService(ServiceContext& ctx);

}  // namespace pse::quantifier
