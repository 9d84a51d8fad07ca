# The git commit the binary is built from, regenerated on every build (rewritten only when it
# changes).
set(SILBENCH_BUILD_INFO_CC ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cc)
add_custom_target(silbench_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${SILBENCH_BUILD_INFO_CC}
          -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${SILBENCH_BUILD_INFO_CC}
  COMMENT "Recording the git commit")

add_library(silbench_experiments
  ${SILBENCH_BUILD_INFO_CC}
  src/build_info.cc
  src/check_job.cc
  src/dataset.cc
  src/dataset_labels.cc
  src/experiment.cc
  src/sweep.cc
  src/sweep_report.cc
  src/track_job.cc
  src/plot.cc
  src/picking_draw.cc
  src/picking_job.cc
  src/png_io.cc
  src/output_dir.cc
  src/render_job.cc
  src/bench_run.cc
  src/run_job.cc
  src/regression.cc)
add_dependencies(silbench_experiments silbench_build_info)
set_source_files_properties(src/build_info.cc PROPERTIES
  COMPILE_DEFINITIONS SILBENCH_VERSION="${PROJECT_VERSION}")
target_include_directories(silbench_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(silbench_experiments
  PUBLIC silbench_core silbench_sim silbench_perception
  PRIVATE silbench_warnings PNG::PNG nlohmann_json::nlohmann_json opencv_core opencv_imgproc
          yaml-cpp PkgConfig::LIBCRYPTO PkgConfig::LIBDEFLATE)
target_include_directories(silbench_experiments SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(silbench src/main.cc)
target_link_libraries(silbench PRIVATE silbench_experiments silbench_warnings CLI11::CLI11)
