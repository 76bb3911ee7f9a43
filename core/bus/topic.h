// A topic names its protobuf message type at compile time and its QoS profile.
#pragma once

#include <string_view>

#include "core/bus/qos.h"

namespace pse::bus {

template <typename Msg>
struct Topic {
  using Message = Msg;
  std::string_view name;
  QosProfile profile;
};

}  // namespace pse::bus
