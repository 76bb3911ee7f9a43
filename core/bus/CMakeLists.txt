# The message bus: typed protobuf publish/subscribe over Cyclone DDS.

file(READ ${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml PSE_LOOPBACK_XML)
configure_file(loopback_config.h.in ${PROJECT_BINARY_DIR}/core/bus/loopback_config.h @ONLY)

pse_library(pse_bus
  SRCS bus_stats.cc participant.cc qos.cc raw_endpoint.cc
  DEPS pse_proto pse_envelope CycloneDDS::ddsc spdlog::spdlog)
