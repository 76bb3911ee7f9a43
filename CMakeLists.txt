cmake_minimum_required(VERSION 3.22)
project(pse LANGUAGES C CXX)

# C++17, Release unless told otherwise; warnings are errors on project code
# only (pse_library / pse_executable / pse_test add them, generated code and
# third-party headers do not get them).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(prometheus-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(GTest REQUIRED)
find_package(yaml-cpp REQUIRED)  # Tests only: the deployment manifests.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Torch REQUIRED)
find_package(ONNX REQUIRED)  # Debian's libonnx-dev: the schema and checker of pse export's ONNX models.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # The metrics endpoints' HTTP server.

include(cmake/pse_helpers.cmake)

# Sanitized trees, each beside the normal one: `make test-sanitize` (ASan +
# UBSan on every object, the unit tests that do not load LibTorch) and
# `make fuzz` (clang, libFuzzer on top; only its `fuzzers` target is built,
# fuzz/CMakeLists.txt).
option(PSE_SANITIZE "AddressSanitizer and UndefinedBehaviorSanitizer on every object" OFF)
option(PSE_FUZZ "Build the libFuzzer targets (clang only; implies PSE_SANITIZE)" OFF)
if(PSE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PSE_FUZZ needs clang (cmake -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(PSE_SANITIZE OR PSE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
enable_testing()

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(symmetry)
add_subdirectory(sim)
add_subdirectory(nn)
add_subdirectory(rollout)
add_subdirectory(quantifier)
add_subdirectory(learner)
add_subdirectory(replay)
add_subdirectory(train)
add_subdirectory(actor)
add_subdirectory(robot)
add_subdirectory(bench)
add_subdirectory(tools)
add_subdirectory(tests)
add_subdirectory(fuzz)
