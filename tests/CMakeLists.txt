# GoogleTest unit tests here; multi-process tests in integration/.

add_library(pse_test_util STATIC util/test_util.cc util/messages.cc)
target_include_directories(pse_test_util PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_link_libraries(pse_test_util PUBLIC pse_core pse_bench GTest::gtest)
target_compile_definitions(pse_test_util PRIVATE PSE_DEFAULT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_library(pse_test_main STATIC util/test_main.cc)
target_link_libraries(pse_test_main PUBLIC pse_test_util)

pse_test(config_test SRCS config_test.cc DEPS pse_config)
pse_test(flags_test SRCS flags_test.cc DEPS pse_core)
pse_test(bus_test SRCS bus_test.cc DEPS pse_core pse_bench)
pse_test(metrics_test SRCS metrics_test.cc DEPS pse_core)
pse_test(sha256_test SRCS sha256_test.cc DEPS pse_core)
pse_test(deploy_test SRCS deploy_test.cc DEPS pse_core yaml-cpp)
add_dependencies(deploy_test pse)  # Checks what the image must carry for the binaries.

add_subdirectory(integration)

pse_test(symmetry_test SRCS symmetry_test.cc DEPS pse_symmetry)
pse_test(sim_test SRCS sim_test.cc DEPS pse_sim)
pse_test(quantify_test SRCS quantify_test.cc DEPS pse_rollout TIMEOUT 300)
pse_test(gae_test SRCS gae_test.cc DEPS pse_exploitation)
pse_test(ppo_terms_test SRCS ppo_terms_test.cc DEPS pse_mappo pse_consistency)
target_compile_options(ppo_terms_test PRIVATE -Wno-unused-parameter)
pse_test(policy_test SRCS policy_test.cc DEPS pse_mappo pse_torchscript_export)
target_compile_options(policy_test PRIVATE -Wno-unused-parameter)
pse_test(train_test SRCS train_test.cc DEPS pse_trainer TIMEOUT 600)
pse_test(replay_test SRCS replay_test.cc DEPS pse_replay pse_rollout)
pse_test(actor_test SRCS actor_test.cc DEPS pse_actor pse_replay)
pse_test(learner_loop_test SRCS learner_loop_test.cc DEPS pse_learner_loop pse_actor)
pse_test(grid_summary_test SRCS grid_summary_test.cc DEPS pse_grid)
pse_test(offpolicy_test SRCS offpolicy_test.cc DEPS pse_offpolicy pse_rollout)
target_compile_options(offpolicy_test PRIVATE -Wno-unused-parameter)
