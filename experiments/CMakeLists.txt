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
  src/calibrate/calibrate.cc
  src/calibrate/calibrate_evaluators.cc
  src/calibrate/box_search.cc
  src/calibrate/calibrate_fit.cc
  src/calibrate/calibrate_html.cc
  src/calibrate/calibrate_record.cc
  src/calibrate/calibrate_report.cc
  src/calibrate/recording_io.cc
  src/check/check_job.cc
  src/check/expectations.cc
  src/dataset/dataset.cc
  src/dataset/dataset_labels.cc
  src/dataset/plan.cc
  src/dataset/randomize.cc
  src/dataset/units.cc
  src/formats/litchi_formats.cc
  src/formats/run_formats.cc
  src/formats/run_readers.cc
  src/jobs/evaluate_job.cc
  src/jobs/fruit_track_job.cc
  src/jobs/fruit_track_tables.cc
  src/jobs/picking_job.cc
  src/jobs/preposition_job.cc
  src/jobs/render_job.cc
  src/jobs/run_job.cc
  src/jobs/track_job.cc
  src/report/picking_draw.cc
  src/report/plot.cc
  src/report/regression.cc
  src/report/trace_plot.cc
  src/sweep/error_budget.cc
  src/sweep/experiment.cc
  src/sweep/slurm.cc
  src/sweep/slurm_programs.cc
  src/sweep/slurm_queue.cc
  src/sweep/slurm_scripts.cc
  src/sweep/sweep.cc
  src/sweep/sweep_plots.cc
  src/sweep/sweep_regression.cc
  src/sweep/sweep_report.cc
  src/sweep/sweep_tables.cc
  src/workers/worker_pool.cc)
add_dependencies(silbench_experiments silbench_build_info)
set_source_files_properties(src/build_info.cc PROPERTIES
  COMPILE_DEFINITIONS SILBENCH_VERSION="${PROJECT_VERSION}")
# bench/src: the one strict YAML reader (scene/yaml_reader.h), which experiment and expectations
# files use too; private to the two modules (yaml-cpp stays out of public headers).
target_include_directories(silbench_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/bench/src)
target_link_libraries(silbench_experiments
  PUBLIC silbench_core silbench_io silbench_bench silbench_sim silbench_perception
  PRIVATE silbench_warnings nlohmann_json::nlohmann_json opencv_core opencv_imgproc yaml-cpp
          NLopt::nlopt)
target_include_directories(silbench_experiments SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# nlohmann/json is a large header most of these files include: parse it once.
silbench_precompile(silbench_experiments <nlohmann/json.hpp> <Eigen/Core> <Eigen/Geometry>)

# The CLI: one file per subcommand, each registering itself (src/cli/command.h). Object files of
# an executable are always linked, so the registrations run.
add_executable(silbench
  src/cli/main.cc
  src/cli/command.cc
  src/cli/scene_args.cc
  src/cli/slurm_args.cc
  src/cli/render_command.cc
  src/cli/run_command.cc
  src/cli/sweep_command.cc
  src/cli/calibrate_command.cc
  src/cli/picking_command.cc
  src/cli/preposition_command.cc
  src/cli/fruit_track_command.cc
  src/cli/dataset_command.cc
  src/cli/track_command.cc
  src/cli/evaluate_command.cc
  src/cli/check_command.cc
  src/cli/verify_command.cc)
target_include_directories(silbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(silbench PRIVATE silbench_experiments silbench_warnings CLI11::CLI11)
# CLI11 is a large header-only library (2.1, no compiled mode) whose inline code every command
# file would generate again: the command files are compiled as one unity translation unit
# (their file-local names are unique for it).
set_target_properties(silbench PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
