# Files out and in: PNG images (libpng / libdeflate), output folders that appear complete or not
# at all, synced and atomic writes, SHA-256. Depends on core only, so tools/ can link it.
add_library(silbench_io src/png_io.cc src/output_dir.cc src/progress_line.cc)
target_include_directories(silbench_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(silbench_io
  PUBLIC silbench_core
  PRIVATE silbench_warnings PNG::PNG PkgConfig::LIBCRYPTO PkgConfig::LIBDEFLATE)
