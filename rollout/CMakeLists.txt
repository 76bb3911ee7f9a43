# What actors, evaluation, the quantifier and the trainers share: stepping
# environments with the Eigen policy (rollouts, paired rollouts for D,
# evaluation) and encoding trajectory chunks. No LibTorch, no learner.
pse_library(pse_rollout SRCS rollout.cc episodes.cc chunks.cc sim_state_draw.cc policy_eval.cc symmetry_estimator.cc DEPS pse_sim pse_eigen_policy pse_episode_check pse_worker_thread pse_weights_gate pse_policy_fit)

# Which published weights to follow, and a weights-topic reader through that
# gate: what actors, one-shot tools and robots' policy nodes share (no simulator).
pse_library(pse_weights_gate SRCS weights_gate.cc DEPS pse_proto)
pse_library(pse_gated_weights SRCS gated_weights.cc DEPS pse_weights_gate pse_bus)

# The whole-episode check alone: the replay links it without the simulator.
pse_library(pse_episode_check SRCS episode_check.cc DEPS pse_task_specs)

# Whether weights fit a task (sizes, layout, action kind): no simulator.
pse_library(pse_policy_fit SRCS policy_fit.cc DEPS pse_task_specs pse_proto)
