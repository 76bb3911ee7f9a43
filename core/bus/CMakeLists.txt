# The message bus: typed protobuf publish/subscribe over Cyclone DDS.

file(READ ${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml PSE_LOOPBACK_XML)
configure_file(loopback_config.h.in ${PROJECT_BINARY_DIR}/core/bus/loopback_config.h @ONLY)

# Debian keeps Cyclone's DDS Security plugins beside the library, in a folder
# the loader does not search; participants name them by full path.
find_path(PSE_DDS_SECURITY_DIR NAMES libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
  NO_DEFAULT_PATH REQUIRED)

pse_library(pse_bus
  SRCS bus_stats.cc participant.cc participant_security.cc qos.cc raw_endpoint.cc wait_set.cc
  DEPS pse_proto pse_envelope pse_security CycloneDDS::ddsc spdlog::spdlog)
target_compile_definitions(pse_bus PRIVATE PSE_DDS_SECURITY_DIR="${PSE_DDS_SECURITY_DIR}")
