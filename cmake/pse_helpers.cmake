# One-line helpers so each folder's CMakeLists reads as a list of modules.

set(PSE_WARNINGS -Wall -Wextra -Werror)

# pse_library(NAME SRCS a.cc b.cc DEPS x y)
function(pse_library name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SRCS})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_compile_options(${name} PRIVATE ${PSE_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

# pse_executable(NAME SRCS main.cc DEPS x y)
function(pse_executable name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SRCS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_compile_options(${name} PRIVATE ${PSE_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
endfunction()

# pse_test(NAME SRCS x_test.cc DEPS x [LABELS integration] [TIMEOUT s])
# Every test runs with the repository's loopback-only Cyclone configuration.
function(pse_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SRCS;DEPS;LABELS" ${ARGN})
  pse_executable(${name} SRCS ${ARG_SRCS} DEPS ${ARG_DEPS} pse_test_main GTest::gtest GTest::gmock)
  add_test(NAME ${name} COMMAND ${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set_tests_properties(${name} PROPERTIES
    TIMEOUT ${ARG_TIMEOUT}
    LABELS "${ARG_LABELS}"
    ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml;PSE_BIN_DIR=${PROJECT_BINARY_DIR}/bin;PSE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# pse_use_tcmalloc(target): the target's malloc is tcmalloc's (Debian's
# libtcmalloc-minimal4), not glibc's. The learner's two update threads
# allocate and free tensors at every minibatch; under glibc they contended on
# its arena locks: in the slowest runs libc and the kernel (futex waits on
# glibc's locks) took 26 % of the learner's CPU, against 12 % in the fastest
# (docs/results/service, "malloc";
# pse train and the service 7.6 % and 6.0 % faster with tcmalloc, in
# interleaved pairs). Linked by its soname, so only the runtime
# package is needed; --no-as-needed keeps it although no symbol is named.
# Sanitized trees keep glibc's: ASan replaces malloc itself.
function(pse_use_tcmalloc target)
  if(PSE_SANITIZE OR PSE_FUZZ)
    return()
  endif()
  find_library(PSE_TCMALLOC NAMES libtcmalloc_minimal.so.4 tcmalloc_minimal)
  if(NOT PSE_TCMALLOC)
    message(FATAL_ERROR "libtcmalloc_minimal.so.4 not found: install Debian's libtcmalloc-minimal4 (make deps-build)")
  endif()
  target_link_libraries(${target} PRIVATE "-Wl,--push-state,--no-as-needed" ${PSE_TCMALLOC} "-Wl,--pop-state")
endfunction()
