# The actor: its loop, the service, and the pse-actor binary.
pse_library(pse_actor SRCS actor_loop.cc DEPS pse_rollout spdlog::spdlog)
pse_library(pse_actor_service SRCS actor_service.cc DEPS pse_actor pse_core)
pse_executable(pse-actor SRCS main.cc DEPS pse_actor_service)
