# QMIX and MADDPG: episode batches, their shared TD terms and train-state
# archive, the two learners and the factory that picks one.
pse_library(pse_offpolicy SRCS episode_batch.cc offpolicy_learner.cc offpolicy_terms.cc train_state_archive.cc qmix.cc maddpg.cc DEPS pse_flat_adam pse_rollout pse_consistency pse_networks ${TORCH_LIBRARIES})
target_compile_options(pse_offpolicy PRIVATE -Wno-unused-parameter)
