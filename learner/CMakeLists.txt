# The learners (MAPPO, QMIX, MADDPG) and the PSE module they share
# (learner/pse/). Only the *_terms, consistency, tensors and learner files
# include LibTorch.
pse_library(pse_exploitation SRCS pse/augment.cc pse/element_draw.cc gae.cc DEPS pse_sim)
pse_library(pse_consistency SRCS pse/consistency.cc tensors.cc DEPS pse_exploitation ${TORCH_LIBRARIES})
target_compile_options(pse_consistency PRIVATE -Wno-unused-parameter)

# Data-parallel learner ranks over LibTorch's c10d Gloo (its headers need libgloo-dev).
pse_library(pse_learner_group SRCS learner_group.cc DEPS pse_proto ${TORCH_LIBRARIES})
target_compile_options(pse_learner_group PRIVATE -Wno-unused-parameter)

pse_library(pse_mappo SRCS mappo.cc ppo_terms.cc DEPS pse_rollout pse_consistency pse_networks pse_learner_group pse_worker_thread ${TORCH_LIBRARIES})
target_compile_options(pse_mappo PRIVATE -Wno-unused-parameter)

# Imitating the task's demonstrator before PPO (mappo.warm_start).
pse_library(pse_warm_start SRCS warm_start.cc DEPS pse_mappo pse_rollout pse_worker_thread)

pse_library(pse_offpolicy SRCS episode_batch.cc offpolicy_learner.cc offpolicy_terms.cc train_state_archive.cc qmix.cc maddpg.cc DEPS pse_rollout pse_consistency pse_networks ${TORCH_LIBRARIES})
target_compile_options(pse_offpolicy PRIVATE -Wno-unused-parameter)

# Torch-free, so that the checkpoint fuzzer links it alone.
pse_library(pse_checkpoint_digest SRCS checkpoint_digest.cc DEPS pse_proto pse_core)
# Checkpoint files: write, list, read the newest readable, prune.
pse_library(pse_checkpoint_files SRCS checkpoint_files.cc DEPS pse_checkpoint_digest)
pse_library(pse_learner_loop SRCS learner_loop.cc DEPS pse_mappo pse_warm_start pse_offpolicy pse_checkpoint_files pse_rollout spdlog::spdlog)
pse_library(pse_learner_service SRCS learner_service.cc DEPS pse_learner_loop pse_core pse_worker_thread)
pse_executable(pse-learner SRCS main.cc DEPS pse_learner_service)
