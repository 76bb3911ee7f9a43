# Benchmarks: libraries that `pse bench …` runs; each prints ratios against a
# baseline measured in the same run.
pse_library(pse_bench SRCS bus_bench.cc chunk_fixture.cc sim_bench.cc replay_bench.cc DEPS pse_core pse_sim pse_replay pse_rollout)

# Benchmarks of the LibTorch parts, kept apart so the light ones build without torch flags.
pse_library(pse_torch_bench SRCS inference_bench.cc learner_bench.cc learners_bench.cc DEPS pse_flat_adam pse_mappo pse_offpolicy pse_learner_group pse_core ${TORCH_LIBRARIES})
target_compile_options(pse_torch_bench PRIVATE -Wno-unused-parameter)
