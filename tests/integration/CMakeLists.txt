# Multi-process and end-to-end tests.

pse_executable(bus_peer SRCS bus_peer.cc DEPS pse_test_util pse_rollout)
pse_test(bus_two_process_test SRCS bus_two_process_test.cc DEPS pse_core LABELS integration TIMEOUT 300)
add_dependencies(bus_two_process_test bus_peer)

pse_test(pse_cli_test SRCS pse_cli_test.cc DEPS pse_core LABELS integration TIMEOUT 300)
add_dependencies(pse_cli_test pse)

pse_test(up_test SRCS up_test.cc DEPS pse_core LABELS integration TIMEOUT 400)
add_dependencies(up_test pse bus_peer)

pse_test(weights_cli_test SRCS weights_cli_test.cc DEPS pse_core LABELS integration TIMEOUT 300)
add_dependencies(weights_cli_test pse)

pse_test(prometheus_test SRCS prometheus_test.cc DEPS pse_core yaml-cpp LABELS integration TIMEOUT 300)
add_dependencies(prometheus_test pse)

pse_test(unicast_discovery_test SRCS unicast_discovery_test.cc DEPS pse_core LABELS integration TIMEOUT 200)
add_dependencies(unicast_discovery_test pse-replay pse-quantifier pse-learner pse-actor)

pse_test(secure_cluster_test SRCS secure_cluster_test.cc DEPS pse_core LABELS integration TIMEOUT 300)
add_dependencies(secure_cluster_test pse bus_peer)

pse_test(load_test SRCS load_test.cc DEPS pse_core LABELS integration TIMEOUT 400)
add_dependencies(load_test pse)

pse_test(chaos_test SRCS chaos_test.cc DEPS pse_core LABELS integration TIMEOUT 500)
add_dependencies(chaos_test pse)
# Both load the machine for minutes: run them alone, so that no other test's
# timing (step rates, probes) is measured under their load.
set_tests_properties(load_test chaos_test PROPERTIES RUN_SERIAL TRUE)

pse_test(robot_loop_test SRCS robot_loop_test.cc DEPS pse_core pse_ros2_msgs pse_task_specs onnx LABELS integration TIMEOUT 300)
add_dependencies(robot_loop_test pse pse-robot)
# Its loop runs in real time: alone, so that no other test's load makes its commands late.
set_tests_properties(robot_loop_test PROPERTIES RUN_SERIAL TRUE)
