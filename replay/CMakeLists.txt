# The replay: its parts; the transport-free servers (on-policy FIFO with actor
# credit, off-policy table), each behind an inbox and an outbox; the DDS
# service that plugs the bus into them; and the pse-replay binary.
pse_library(pse_replay SRCS actor_credit.cc chunk_check.cc onpolicy_buffer.cc offpolicy_table.cc pending_requests.cc request_check.cc learner_versions.cc ledger.cc DEPS pse_task_specs prometheus-cpp::core spdlog::spdlog Threads::Threads)
pse_library(pse_replay_server SRCS onpolicy_server.cc offpolicy_server.cc table_checkpoint.cc DEPS pse_replay pse_episode_check pse_sealed_files spdlog::spdlog)  # No simulator: specs only.
pse_library(pse_replay_service SRCS replay_service.cc replay_metrics.cc DEPS pse_replay_server pse_core)
pse_executable(pse-replay SRCS main.cc DEPS pse_replay_service)
