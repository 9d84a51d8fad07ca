add_library(silbench_sim
  src/physics/bench_world_config.cc
  src/physics/bench_world.cc
  src/physics/cluster_config.cc
  src/physics/litchi_cluster.cc
  src/render/gl_context.cc
  src/render/gl_api.cc
  src/render/osmesa_context.cc
  src/render/egl_context.cc
  src/render/gltf_asset.cc
  src/render/renderer.cc
  src/render/gpu_asset.cc
  src/render/shadows.cc
  src/render/motion_blur.cc
  src/render/fast_blur.cc
  src/render/gltf_validation.cc
  src/render/sensor_noise.cc
  src/render/stereo_depth.cc
  src/render/colour_camera.cc
  src/render/imager.cc
  src/render/lens_warp.cc
  src/render/procedural_texture.cc
  src/render/lit_programs.cc
  src/stage_config.cc
  src/tube_bench_rig_config.cc
  src/tube_bench_rig.cc
  src/tube_bench_truth.cc
  src/litchi_rig_config.cc
  src/litchi_look.cc
  src/litchi_rig.cc
  src/litchi_camera.cc
  src/litchi_view_truth.cc
  src/calibration_board.cc
  src/orchard.cc
  src/litchi_tree.cc
  src/litchi_skin.cc
  src/plant_assets.cc
  src/litchi_stage.cc
  src/physics_engine.cc)
target_include_directories(silbench_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Bullet, GL/OSMesa/EGL, GLM and tinygltf are private: no public header names them. The scene files
# are read in experiments/ (scene/), which fills each module's own config.
target_link_libraries(silbench_sim
  PUBLIC silbench_core
  PRIVATE silbench_warnings PkgConfig::BULLET PkgConfig::OSMESA PkgConfig::EGL glm::glm TinyGLTF::TinyGLTF
          nlohmann_json::nlohmann_json)
silbench_precompile(silbench_sim <Eigen/Core> <Eigen/Geometry> <string> <vector>)
