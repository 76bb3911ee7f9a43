# MAPPO + PSE. Only mappo.cc and ppo_terms.cc include LibTorch.
pse_library(pse_rollout SRCS rollout.cc gae.cc augment.cc chunks.cc policy_eval.cc DEPS pse_sim pse_eigen_policy)

pse_library(pse_mappo SRCS mappo.cc ppo_terms.cc DEPS pse_rollout pse_networks ${TORCH_LIBRARIES})
target_compile_options(pse_mappo PRIVATE -Wno-unused-parameter)

pse_library(pse_trainer SRCS trainer.cc symmetry_source.cc checkpoint_files.cc DEPS pse_mappo pse_quantify)
pse_library(pse_learner_loop SRCS learner_loop.cc DEPS pse_trainer spdlog::spdlog)
pse_library(pse_learner_service SRCS learner_service.cc DEPS pse_learner_loop pse_core)
pse_executable(pse-learner SRCS main.cc DEPS pse_learner_service)
