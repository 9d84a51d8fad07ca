add_executable(silbench_make_assets make_assets.cc)
target_link_libraries(silbench_make_assets PRIVATE silbench_core silbench_io
                      silbench_warnings nlohmann_json::nlohmann_json)
