// The actor service: an ActorLoop wired to the bus (chunks out, weights in)
// with its metrics. Steps until the stop flag; weights are taken without
// waiting, so stepping never blocks on the network once a policy exists.
#pragma once

#include <string>

#include "core/service.h"

namespace pse::actor {

// `actor_id`: from --id, or hostname-pid when empty. `index` ≥ 0 offsets the
// metrics port and the seed, so actors can be added at any time on one host;
// index −1 marks a replica in its own container (compose --scale, Kubernetes):
// it takes the configured port as is and seeds from a hash of its id (the
// container's hostname is unique, so replicas step different episodes).
void RunActorService(ServiceContext& ctx, std::string actor_id, int index);

}  // namespace pse::actor
