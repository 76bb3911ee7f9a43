# libFuzzer targets for every decoder of outside input (issue 14, part 3).
# The fuzzers build only in a clang tree configured with -DPSE_FUZZ=ON
# (`make fuzz`); the seed corpus comes from real messages (`make fuzz-corpus`,
# committed under fuzz/corpus). Checkpoints are fuzzed up to their digest
# check: LibTorch (not built here) only reads a checkpoint whose digest matched.
if(PSE_FUZZ)
  add_custom_target(fuzzers)
  function(pse_fuzzer name)
    cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
    pse_executable(${name} SRCS ${ARG_SRCS} DEPS ${ARG_DEPS})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers ${name})
  endfunction()
  pse_fuzzer(config_fuzzer SRCS config_fuzzer.cc DEPS pse_config)
  pse_fuzzer(weights_fuzzer SRCS weights_fuzzer.cc DEPS pse_eigen_policy)
  pse_fuzzer(chunk_fuzzer SRCS chunk_fuzzer.cc DEPS pse_replay pse_rollout)
  pse_fuzzer(sim_state_fuzzer SRCS sim_state_fuzzer.cc DEPS pse_sim)
  pse_fuzzer(symmetry_fuzzer SRCS symmetry_fuzzer.cc DEPS pse_symmetry)
  pse_fuzzer(checkpoint_fuzzer SRCS checkpoint_fuzzer.cc DEPS pse_checkpoint_digest)
else()
  pse_executable(make_corpus SRCS make_corpus.cc DEPS pse_rollout pse_test_util)
  set_target_properties(make_corpus PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
