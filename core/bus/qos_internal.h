// Builds Cyclone QoS objects for a profile. Only bus .cc files include this.
#pragma once

#include <dds/dds.h>

#include <memory>

#include "core/bus/participant.h"
#include "core/bus/qos.h"

namespace pse::bus {

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

// Reader and writer QoS of the same profile are identical (they must match).
QosPtr MakeEndpointQos(QosProfile profile, const BusOptions& options);

}  // namespace pse::bus
