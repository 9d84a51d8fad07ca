add_library(silbench_experiments
  src/png_io.cc
  src/output_dir.cc
  src/render_job.cc
  src/bench_run.cc
  src/run_job.cc
  src/regression.cc)
target_include_directories(silbench_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(silbench_experiments
  PUBLIC silbench_core silbench_sim silbench_perception
  PRIVATE silbench_warnings PNG::PNG nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
target_include_directories(silbench_experiments SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(silbench src/main.cc)
target_link_libraries(silbench PRIVATE silbench_experiments silbench_warnings CLI11::CLI11)
