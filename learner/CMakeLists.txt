# The learners, one folder per concern, each its own CMake file:
#   pse/         the PSE module every learner calls (transforms under g, the draw, the consistency terms)
#   mappo/       MAPPO: GAE, the PPO terms, the learner, the warm start
#   offpolicy/   QMIX and MADDPG behind one OffPolicyLearner
#   checkpoint/  checkpoint files and their digest (torch-free)
# Here: what they share (Eigen <-> LibTorch, the data-parallel group) and the
# service (the learner loop, pse-learner). Only the *_terms, consistency,
# tensors and learner files include LibTorch.
pse_library(pse_tensors SRCS tensors.cc DEPS Eigen3::Eigen ${TORCH_LIBRARIES})
target_compile_options(pse_tensors PRIVATE -Wno-unused-parameter)

# Data-parallel learner ranks over LibTorch's c10d Gloo (its headers need libgloo-dev).
pse_library(pse_learner_group SRCS learner_group.cc DEPS pse_proto ${TORCH_LIBRARIES})
target_compile_options(pse_learner_group PRIVATE -Wno-unused-parameter)

# Adam fused over a network's tensors: the same steps, a quarter of the time (pse bench learner).
pse_library(pse_flat_adam SRCS flat_adam.cc DEPS ${TORCH_LIBRARIES})
target_compile_options(pse_flat_adam PRIVATE -Wno-unused-parameter)

add_subdirectory(pse)
add_subdirectory(mappo)
add_subdirectory(offpolicy)
add_subdirectory(checkpoint)

# The loop's endpoints, and the bus's batch source: LibTorch-free.
pse_library(pse_learner_endpoints SRCS learner_endpoints.cc DEPS pse_proto)
pse_library(pse_bus_batches SRCS bus_batches.cc DEPS pse_learner_endpoints pse_bus spdlog::spdlog)
pse_library(pse_learner_loop SRCS learner_loop.cc DEPS pse_learner_endpoints pse_mappo pse_warm_start pse_offpolicy pse_checkpoint_files pse_rollout spdlog::spdlog)
pse_library(pse_learner_service SRCS learner_service.cc DEPS pse_learner_loop pse_bus_batches pse_core pse_worker_thread)
pse_executable(pse-learner SRCS main.cc DEPS pse_learner_service)
pse_use_tcmalloc(pse-learner)  # Its update threads allocate at every minibatch.
