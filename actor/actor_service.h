// The actor service: an ActorLoop wired to the bus (chunks out, weights in)
// with its metrics. Steps until the stop flag; weights are taken without
// waiting, so stepping never blocks on the network once a policy exists.
#pragma once

#include <string>

#include "core/service.h"

namespace pse::actor {

// `actor_id`: from --id, or hostname-pid when empty. `index` offsets the
// metrics port and the seed, so actors can be added at any time.
void RunActorService(ServiceContext& ctx, std::string actor_id, int index);

}  // namespace pse::actor
