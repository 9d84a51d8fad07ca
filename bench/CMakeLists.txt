add_executable(silbench_bench_render bench_render.cc)
target_compile_definitions(silbench_bench_render PRIVATE SILBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The bench library and the modules only: a benchmark does not link the CLI's code.
target_link_libraries(silbench_bench_render PRIVATE silbench_bench silbench_sim silbench_perception
                      silbench_warnings)

add_executable(silbench_bench_detector bench_detector.cc)
target_compile_definitions(silbench_bench_detector PRIVATE SILBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(silbench_bench_detector PRIVATE silbench_bench silbench_sim silbench_perception
                      silbench_warnings)
