#include "core/bus/qos_internal.h"

namespace pse::bus {

QosPtr MakeEndpointQos(QosProfile profile, const BusOptions& options) {
  QosPtr qos(dds_create_qos());
  const dds_duration_t max_blocking = DDS_MSECS(options.max_blocking.count());
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, max_blocking);
  switch (profile) {
    case QosProfile::kStream: {
      const int32_t depth = static_cast<int32_t>(options.stream_max_samples);
      dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_resource_limits(qos.get(), depth, DDS_LENGTH_UNLIMITED, depth);
      dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
      break;
    }
    case QosProfile::kLatest:
      dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
  }
  return qos;
}

}  // namespace pse::bus
