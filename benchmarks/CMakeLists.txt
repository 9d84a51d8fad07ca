add_executable(silbench_bench_render bench_render.cc)
target_compile_definitions(silbench_bench_render PRIVATE SILBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The bench library and the modules only: a benchmark does not link the CLI's code.
target_link_libraries(silbench_bench_render PRIVATE silbench_bench silbench_sim silbench_perception
                      silbench_warnings)

add_executable(silbench_bench_detector bench_detector.cc)
target_compile_definitions(silbench_bench_detector PRIVATE SILBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(silbench_bench_detector PRIVATE silbench_bench silbench_sim silbench_perception
                      silbench_warnings)

# The device-under-test protocol's cost: an instantly answering client and the benchmark.
add_executable(silbench_dut_echo_client dut_echo_client.cc)
target_link_libraries(silbench_dut_echo_client PRIVATE silbench_warnings)
add_executable(silbench_bench_dut bench_dut.cc)
target_compile_definitions(silbench_bench_dut PRIVATE
  SILBENCH_DUT_ECHO="$<TARGET_FILE:silbench_dut_echo_client>")
target_link_libraries(silbench_bench_dut PRIVATE silbench_perception silbench_warnings)
add_dependencies(silbench_bench_dut silbench_dut_echo_client)
