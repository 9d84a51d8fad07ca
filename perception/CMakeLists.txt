add_library(silbench_perception
  src/linear_assignment.cc
  src/kalman_box_filter.cc
  src/byte_tracker.cc
  src/pta_trigger.cc
  src/classical_detector.cc
  src/onnx_detector.cc
  src/onnx_segmenter.cc
  src/detector_config.cc
  src/trigger_pipeline.cc
  src/frame_undistorter.cc
  src/detector_error_model.cc
  src/stereo/sgbm_matcher.cc
  src/stereo/stereo_calibration.cc
  src/stereo/box_pairing.cc
  src/picking/picking_point.cc
  src/picking/picking_config.cc
  src/picking/structure_depth.cc
  src/picking/fruit_instances.cc
  src/picking/contour_normals.cc
  src/picking/fruit_detector.cc
  src/external/child_process.cc
  src/external/dut_client.cc)
target_include_directories(silbench_perception PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# perception sees pixels, intrinsics and time (core) only; OpenCV stays private.
target_link_libraries(silbench_perception
  PUBLIC silbench_core
  PRIVATE silbench_warnings nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_calib3d opencv_dnn)
silbench_precompile(silbench_perception <Eigen/Core> <opencv2/core.hpp> <opencv2/imgproc.hpp>)
target_include_directories(silbench_perception SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
