// The tube trigger bench as the rig builds it: the physical world (bench_world_config.h), the
// D455-like RGB-D camera that watches it, the lighting and the lab around the belt. Plain
// aggregates with defaults (shared/papers/trunk_seek_test_bench_pta.txt §2.3 and
// shared/reference/sensors.md), SI units unless the name says otherwise. Keys reported by
// Validate() are those of the scene file ("camera.fps", "scenery.wall_y").
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "silbench/sim/physics/bench_world_config.h"
#include "silbench/sim/render/gl_context.h"
#include "silbench/sim/render/imager.h"
#include "silbench/sim/render/sensor_noise.h"
#include "silbench/sim/stage_config.h"

namespace silbench::sim {

struct CameraConfig {
  Eigen::Vector3d position{0.0, -0.9, 0.92};  // m, world
  Eigen::Vector3d look_at{0.0, 0.0, 0.88};
  Eigen::Vector3d up{0.0, 0.0, 1.0};
  int width = 848;         // px
  int height = 480;        // px
  double hfov_deg = 90.0;  // D455 RGB
  double fps = 30.0;
  double first_frame_time = 2.0;  // s, capture time of frame 0 (the end of the belt ramp)
  // Exposure: the auto exposure picks exposure time and gain (render/imager.h); shutter priority
  // keeps exposure_ms and picks the gain; manual takes exposure_ms and gain as they are.
  render::ExposureMode exposure_mode = render::ExposureMode::kAuto;
  double exposure_ms = 8.0;  // manual and shutter priority
  double gain = 1.0;         // manual
  render::AutoExposureConfig auto_exposure;
  render::ImagerConfig imager;
  // Lens distortion (Brown-Conrady k1, k2, p1, p2, k3, OpenCV's order): the images are formed
  // through it, and the intrinsics the camera reports carry it (perception undistorts only if
  // its config says so). Default: a D455 colour stream's factory coefficients
  // (docs/error_sources.md).
  bool lens_distortion = true;
  std::array<double, 5> distortion{-0.0565, 0.0682, 0.00037, 0.00069, -0.0218};
  // Motion blur over the exposure (docs/error_sources.md): `fast` (the default) forms the
  // exposure's integral from the one capture render, each moving pixel's colour integrated along
  // its image motion (its depth and its item's velocity) over the static layer
  // (render/motion_blur.h FastBlurInto); `integrate` draws sub-frames spread over the exposure
  // and averages them (the reference, 8 renders a frame). The scene key takes fast, integrate,
  // true (= the default method) or false (off).
  enum class BlurMethod { kIntegrate, kFast };
  bool motion_blur = true;
  BlurMethod blur_method = BlurMethod::kFast;
  // Sub-frames averaged over the exposure window: enough that the nearest belt surface moves at
  // most blur_max_step_px between two of them, at most blur_subframes.
  int blur_subframes = 8;
  double blur_max_step_px = 0.5;
  // Additive Gaussian noise in DN (0..255) per channel on top of the imager's shot and read
  // noise; 0 = none.
  double rgb_noise_std = 0.0;
  double near = 0.05;  // m, GL clip planes
  double far = 20.0;
  render::DepthNoiseConfig depth;

  void Validate() const;  // ConfigError: position, width, ..., imager.*, depth.baseline
};

// No Validate() of its own: TubeBenchRigConfig checks its colours, wall_y and box_asset under
// scenery.* (props: each as PropConfig::Validate).
struct SceneryConfig {
  bool floor = true;
  Eigen::Vector3d floor_color{0.45, 0.44, 0.42};
  bool wall = true;
  double wall_y = 1.6;  // m, a lab wall behind the belt
  Eigen::Vector3d wall_color{0.72, 0.74, 0.76};
  std::string box_asset = "box.gltf";
  std::vector<PropConfig> props;  // boxes only on the tube bench
  // Non-zero: a procedural texture on the boxes (floor, wall, belt frame, props), 0.5 m a repeat.
  std::uint64_t texture_variant = 0;
};

struct TubeBenchRigConfig {
  std::string assets_dir;  // where the glTF assets are, absolute or relative to the working dir
  BenchWorldConfig world;
  CameraConfig camera;
  LightingConfig lighting;
  SceneryConfig scenery;
  render::GlBackend gl_backend = render::GlBackend::kAuto;  // render.backend

  void Validate() const;  // the world's keys, camera.*, lighting.*, scenery.*
};

}  // namespace silbench::sim
