find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(silbench_tests
  core/statistics_test.cc
  core/subprocess_test.cc
  io/output_dir_test.cc
  io/progress_line_test.cc
  io/png_io_test.cc
  sim/physics_test.cc
  sim/render_test.cc
  sim/renderer_test.cc
  sim/fast_blur_test.cc
  sim/gl_backend_test.cc
  sim/gltf_loader_test.cc
  sim/litchi_cluster_test.cc
  sim/litchi_cameras_test.cc
  sim/stereo_depth_test.cc
  sim/litchi_stage_test.cc
  sim/litchi_tree_test.cc
  sim/litchi_look_test.cc
  perception/perception_test.cc
  perception/detector_test.cc
  perception/detector_error_model_test.cc
  perception/onnx_detector_test.cc
  perception/onnx_segmenter_test.cc
  perception/stereo_test.cc
  perception/stereo_calibration_test.cc
  perception/picking_test.cc
  perception/structure_depth_test.cc
  perception/box_pairing_test.cc
  perception/fruit_instances_test.cc
  perception/contour_normals_test.cc
  perception/tracker_compat_test.cc
  perception/dut_test.cc
  bench/scene_loader_test.cc
  experiments/cli_test.cc
  bench/metrics_test.cc
  experiments/evaluate_test.cc
  experiments/bench_loop_test.cc
  experiments/regression_test.cc
  experiments/experiment_test.cc
  experiments/slurm_test.cc
  experiments/sweep_test.cc
  experiments/picking_job_test.cc
  experiments/picking_draw_test.cc
  experiments/preposition_test.cc
  experiments/litchi_model_test.cc
  experiments/dataset_labels_test.cc
  experiments/fruit_track_test.cc
  experiments/dataset_test.cc
  experiments/dataset_keys_test.cc
  experiments/track_test.cc
  experiments/check_test.cc
  experiments/worker_pool_test.cc
  experiments/calibrate_test.cc
  experiments/box_search_test.cc
  experiments/dut_run_test.cc)
# The suites mirror the modules (tests/<module>/); test_util.h is shared by all.
target_include_directories(silbench_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(silbench_tests PRIVATE
  SILBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SILBENCH_BINARY_DIR="${PROJECT_BINARY_DIR}"
  SILBENCH_CLI="$<TARGET_FILE:silbench>" SILBENCH_PYTHON="${SILBENCH_PYTHON}")
target_link_libraries(silbench_tests PRIVATE silbench_experiments silbench_sim silbench_perception silbench_core
                      silbench_warnings GTest::gtest_main nlohmann_json::nlohmann_json
                      opencv_core opencv_calib3d)
# OpenCV is the outside reference some tests compare with (projectPoints for the lens model).
target_include_directories(silbench_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(silbench_tests silbench silbench_make_assets)
silbench_precompile(silbench_tests <gtest/gtest.h> <nlohmann/json.hpp> <Eigen/Core> <Eigen/Geometry>)
gtest_discover_tests(silbench_tests DISCOVERY_TIMEOUT 60)

# tools/onnx_for_opencv.py on torch-built heads of the Ultralytics structure at every opset 11..17,
# and on real Ultralytics exports where a folder of them is at hand (shared/models/README.md).
set(SILBENCH_REAL_MODELS_DIR "${PROJECT_SOURCE_DIR}/../shared/models" CACHE PATH
    "Real Ultralytics ONNX exports for the converter test (skipped where absent)")
add_test(NAME OnnxForOpencvConverter
         COMMAND ${SILBENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/onnx/test_onnx_for_opencv.py
                 --work ${PROJECT_BINARY_DIR}/test_scratch/onnx_converter
                 --real-models ${SILBENCH_REAL_MODELS_DIR})
set_tests_properties(OnnxForOpencvConverter PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     LABELS python)

# The module layering of ARCHITECTURE.md (tests/check_layering.cmake says which rule is which).
add_test(NAME ModuleLayering
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
# No file over 600 lines and no function over 100 outside tests/ (ARCHITECTURE.md, "Rules").
add_test(NAME SourceSizeLimits
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_sizes.sh ${PROJECT_SOURCE_DIR})
# assets/ is exactly what tools/make_assets.cc writes.
add_test(NAME AssetsAreReproducible
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:silbench_make_assets>
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${PROJECT_BINARY_DIR}/test_scratch/assets
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_assets.cmake)
# The loaders under mutation (fuzz_loaders.cc): a short seeded budget here, a long run in
# BENCHMARKS.md.
add_executable(silbench_fuzz_loaders experiments/fuzz_loaders.cc)
target_link_libraries(silbench_fuzz_loaders PRIVATE silbench_experiments silbench_sim silbench_core
                      silbench_warnings nlohmann_json::nlohmann_json)
add_test(NAME FuzzLoaders
         COMMAND silbench_fuzz_loaders --source-dir ${PROJECT_SOURCE_DIR}
                 --work ${PROJECT_BINARY_DIR}/test_scratch/fuzz_loaders --seed 1 --cases 5000)
set_tests_properties(FuzzLoaders PROPERTIES TIMEOUT 600)

# `silbench sweep --slurm` against a real single-node Slurm it starts and stops itself (munged,
# slurmctld, slurmd); skipped, saying why, without Slurm (apt-get install slurm-wlm munge) or root.
add_test(NAME SlurmSweepEndToEnd
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_sweep_test.sh $<TARGET_FILE:silbench>
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_scratch/slurm_end_to_end)
set_tests_properties(SlurmSweepEndToEnd PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS slurm)
