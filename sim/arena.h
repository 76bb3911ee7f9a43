// Static arena pieces shared by tasks.
#pragma once

#include "sim/world.h"

namespace pse::sim {

// Four walls at x = ±inner_half_size and y = ±inner_half_size, as static
// planes: sphere–plane contacts are analytic, so walls keep a level-0 world
// exactly equivariant (long boxes do not: their GJK contacts depend on
// orientation).
void AddSquareWalls(World& world, double inner_half_size);

}  // namespace pse::sim
