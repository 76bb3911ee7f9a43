# MAPPO: GAE and value normalisation (torch-free), the PPO terms and the
# learner (LibTorch), and the warm start that imitates the task's demonstrator.
pse_library(pse_gae SRCS gae.cc DEPS pse_symmetry Eigen3::Eigen)
pse_library(pse_mappo SRCS mappo.cc ppo_terms.cc DEPS pse_flat_adam pse_gae pse_rollout pse_consistency pse_networks pse_learner_group pse_worker_thread ${TORCH_LIBRARIES})
target_compile_options(pse_mappo PRIVATE -Wno-unused-parameter)
pse_library(pse_warm_start SRCS warm_start.cc DEPS pse_mappo pse_rollout pse_worker_thread)
