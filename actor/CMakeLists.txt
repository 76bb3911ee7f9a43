# The actor's loop (the DDS service comes with the distributed-service issue).
pse_library(pse_actor SRCS actor_loop.cc DEPS pse_rollout spdlog::spdlog)
