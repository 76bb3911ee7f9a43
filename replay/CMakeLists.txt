# The replay service: its parts, the service loop, and the pse-replay binary.
pse_library(pse_replay SRCS actor_credit.cc chunk_check.cc onpolicy_buffer.cc offpolicy_table.cc pending_requests.cc ledger.cc DEPS pse_task_specs prometheus-cpp::core Threads::Threads)
pse_library(pse_replay_service SRCS replay_service.cc offpolicy_service.cc DEPS pse_replay pse_episode_check pse_core)  # No simulator: specs only.
pse_executable(pse-replay SRCS main.cc DEPS pse_replay_service)
