cmake_minimum_required(VERSION 3.22)
project(SILBench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SILBENCH_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(SILBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SILBENCH_BUILD_TESTS "Build the tests" ON)
option(SILBENCH_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(SILBENCH_PCH "Precompile the third-party headers most files parse (Eigen, OpenCV, json, gtest)" ON)
# Debian's interpreter (python3-onnx, -numpy, -opencv, -torch): the tools and the tests that build
# ONNX graphs run with it, not with whatever python3 comes first on PATH.
set(SILBENCH_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with Debian's python3-* packages")

# Warnings and sanitizers are attached per target through this interface library,
# never as global flags.
add_library(silbench_warnings INTERFACE)
target_compile_options(silbench_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(SILBENCH_WERROR)
  target_compile_options(silbench_warnings INTERFACE -Werror)
endif()
if(SILBENCH_SANITIZE)
  target_compile_options(silbench_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(silbench_warnings INTERFACE -fsanitize=address,undefined)
endif()

# A target's precompiled header of third-party headers (they never change between builds; parsing
# them is most of a file's compile time). SILBENCH_PCH=OFF builds without (the figures in
# BENCHMARKS.md, "CI time", compare the two).
function(silbench_precompile target)
  if(SILBENCH_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)  # render.backend: egl (libegl-dev, glvnd)
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)  # SHA-256 for manifests
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)  # fast PNGs for datasets
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(NLopt REQUIRED)   # silbench calibrate's optimisers (libnlopt-dev)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d dnn)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(bench)
add_subdirectory(experiments)
add_subdirectory(tools)

if(SILBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SILBENCH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# The module layering of shared/ARCHITECTURE.md is checked on every build: a forbidden include
# fails the build, not only the tests.
add_custom_target(check_layering ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/tests/check_layering.cmake
  COMMENT "Checking module layering")
