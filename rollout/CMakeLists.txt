# What actors, evaluation, the quantifier and the trainers share: stepping
# environments with the Eigen policy (rollouts, paired rollouts for D,
# evaluation) and encoding trajectory chunks. No LibTorch, no learner.
pse_library(pse_rollout SRCS rollout.cc episodes.cc chunks.cc policy_eval.cc symmetry_estimator.cc weights_gate.cc DEPS pse_sim pse_eigen_policy pse_episode_check pse_worker_thread)

# The whole-episode check alone: the replay links it without the simulator.
pse_library(pse_episode_check SRCS episode_check.cc DEPS pse_task_specs)
