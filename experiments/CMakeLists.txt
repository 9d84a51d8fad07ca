# The git commit the binary is built from, regenerated on every build (rewritten only when it
# changes).
set(SILBENCH_BUILD_INFO_CC ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cc)
add_custom_target(silbench_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${SILBENCH_BUILD_INFO_CC}
          -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${SILBENCH_BUILD_INFO_CC}
  COMMENT "Recording the git commit")

# The scene schema: scene files -> the bench configs composed of each module's own config.
add_library(silbench_scene
  src/scene/yaml_reader.cc
  src/scene/scene_loader.cc
  src/scene/bench_config.cc
  src/loop/edge_device.cc
  src/dataset/dataset_config.cc)
target_include_directories(silbench_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(silbench_scene
  PUBLIC silbench_core silbench_sim silbench_perception
  PRIVATE silbench_warnings yaml-cpp)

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
  src/render_job.cc
  src/loop/bench_run.cc
  src/loop/picking_truth.cc
  src/loop/trigger_scoring.cc
  src/loop/truth_association.cc
  src/run_job.cc
  src/regression.cc)
add_dependencies(silbench_experiments silbench_build_info)
set_source_files_properties(src/build_info.cc PROPERTIES
  COMPILE_DEFINITIONS SILBENCH_VERSION="${PROJECT_VERSION}")
target_include_directories(silbench_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(silbench_experiments
  PUBLIC silbench_core silbench_io silbench_scene silbench_sim silbench_perception
  PRIVATE silbench_warnings nlohmann_json::nlohmann_json opencv_core opencv_imgproc yaml-cpp)
target_include_directories(silbench_experiments SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(silbench src/main.cc)
target_link_libraries(silbench PRIVATE silbench_experiments silbench_warnings CLI11::CLI11)
