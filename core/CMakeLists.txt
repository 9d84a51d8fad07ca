add_library(silbench_core src/camera_model.cc src/config_error.cc src/parse.cc src/statistics.cc
            src/subprocess.cc)
target_include_directories(silbench_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(silbench_core PUBLIC Eigen3::Eigen PRIVATE silbench_warnings)
