find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(silbench_tests
  physics_test.cc)
target_compile_definitions(silbench_tests PRIVATE
  SILBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SILBENCH_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(silbench_tests PRIVATE silbench_experiments silbench_sim silbench_core
                      silbench_warnings GTest::gtest_main)
gtest_discover_tests(silbench_tests DISCOVERY_TIMEOUT 60)
