# What every service links: logging, errors, metrics, process helpers, flags,
# the typed config and the DDS + protobuf bus.
add_subdirectory(config)
add_subdirectory(security)
add_subdirectory(bus)

# SHA-256 and sealed files (checkpoints, the replay's table): protobuf, no bus.
pse_library(pse_sealed_files SRCS sha256.cc sealed_files.cc DEPS protobuf::libprotobuf spdlog::spdlog)

pse_library(pse_core
  SRCS logging.cc memory.cc metrics.cc bus_metrics.cc process_metrics.cc process.cc crash_loop.cc flags.cc service.cc http_get.cc free_port.cc
  DEPS pse_sealed_files pse_bus pse_config prometheus-cpp::core PkgConfig::HTTPLIB spdlog::spdlog Threads::Threads)

# One helper thread for work split in two halves (the learner's actor and critic passes).
pse_library(pse_worker_thread SRCS worker_thread.cc DEPS Threads::Threads)
