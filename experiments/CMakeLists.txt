add_library(silbench_experiments
  src/png_io.cc
  src/output_dir.cc
  src/render_job.cc)
target_include_directories(silbench_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(silbench_experiments
  PUBLIC silbench_core silbench_sim
  PRIVATE silbench_warnings PNG::PNG nlohmann_json::nlohmann_json)

add_executable(silbench src/main.cc)
target_link_libraries(silbench PRIVATE silbench_experiments silbench_warnings CLI11::CLI11)
