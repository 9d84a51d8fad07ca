# The bench library: the benches as a library without the CLI's code (experiments/ builds its jobs,
# sweeps, datasets and CLI on it; benchmarks/ links it): the scene schema (scene files -> bench
# configs composed of each module's own config), the closed loops with their scoring, and the
# detection and tracking metrics (COCO AP, CLEAR, IDF1, HOTA).
add_library(silbench_bench
  src/scene/yaml_reader.cc
  src/scene/scene_loader.cc
  src/scene/model_probes.cc
  src/scene/tube_bench_schema.cc
  src/scene/litchi_bench_schema.cc
  src/scene/error_source_schema.cc
  src/scene/set_file.cc
  src/scene/bench_config.cc
  src/scene/dataset_config.cc
  src/loop/bench_run.cc
  src/loop/edge_device.cc
  src/loop/litchi_scoring.cc
  src/loop/picking_truth.cc
  src/loop/stereo_rig_calibration.cc
  src/loop/trigger_scoring.cc
  src/loop/truth_association.cc
  src/metrics/detection_metrics.cc
  src/metrics/tracking_metrics.cc)
target_include_directories(silbench_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(silbench_bench
  PUBLIC silbench_core silbench_sim silbench_perception
  PRIVATE silbench_warnings silbench_io yaml-cpp)
silbench_precompile(silbench_bench <Eigen/Core> <Eigen/Geometry> <string> <vector>)
