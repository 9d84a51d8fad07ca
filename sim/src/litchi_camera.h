// One colour camera of the litchi rig (private to sim/src): its nominal model (the design, what a
// nominal calibration knows), its model as built (the lens intrinsics and pose the images are
// formed with: tolerances drawn once from the rig's seed), the pinhole it renders and the lens
// warp; ShootStill forms a still view (render/colour_camera.h). With ideal imaging as built is
// nominal (less an explicit mounting error), the pinhole is the camera itself and the view is
// the render as lit plus Gaussian DN.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "silbench/core/camera_model.h"
#include "silbench/sim/litchi_rig_config.h"
#include "silbench/sim/render/colour_camera.h"
#include "silbench/sim/render/lens_warp.h"
#include "silbench/sim/render/renderer.h"
#include "silbench/sim/render/sensor_noise.h"
#include "silbench/sim/render_size.h"

namespace silbench::sim {

struct LitchiCamera {
  render::ColourCameraConfig config;
  CameraModel nominal;   // the design; its distortion is the nominal lens's when reported
  CameraModel as_built;  // what the images show (distortion included when formed through it)
  CameraModel pinhole;   // as_built's pose, the pinhole intrinsics it is rendered with
  bool warped = false;   // false: the render is the image

  // `lens`: the as-built lens intrinsics (distortion when the lens forms the images); `render`:
  // the renderer's size (at least the pinhole's; std::logic_error otherwise), the pinhole
  // centred in it.
  void Build(const CameraIntrinsics& lens, const RenderSize& render);
  bool physical() const { return config.imaging == render::Imaging::kPhysical; }
  // The lens warp (when warped), built on first use: a rig's camera that takes no view (the
  // stereo pair in a dataset of RGB-D views) never pays for undistorting its every pixel.
  // Not thread-safe (a rig is used by one thread).
  const render::LensWarp& Warp() const;

 private:
  mutable std::shared_ptr<const render::LensWarp> warp_;
};

// The pinhole intrinsics a lens needs (lens_warp.h), for physical imaging with distortion.
CameraIntrinsics LitchiPinhole(const render::ColourCameraConfig& camera,
                               const CameraIntrinsics& lens);

// A still view: exposure (`*setting` as given when `metered`, else the camera's own, written
// back), the render at its light scale, the optics' blur, the lens, then noise from
// `bank` at `noise_seed`. `clean`, when given, receives the colour image before its noise.
struct StillShot {
  const std::vector<render::DrawItem>* items = nullptr;
  const render::Lighting* light = nullptr;
  double illuminance_lux = 500.0;
  render::RenderRequest request;
  double near = 0.05, far = 50.0;
  Eigen::Vector3d velocity_W = Eigen::Vector3d::Zero();  // the camera's, m/s (rolling shutter)
};
render::RenderOutput ShootStill(const LitchiCamera& camera, render::Renderer& renderer,
                                const StillShot& shot, const render::NoiseBank& bank,
                                std::uint64_t noise_seed, bool metered,
                                render::ExposureSetting* setting, ImageRgb8* clean = nullptr);

// The rig's cameras as built (litchi_rig.h): with ideal imaging the nominal pair (the right one
// with the explicit mounting error) and RGB-D camera; with physical imaging each stereo camera
// also with its tolerances (focal length, centre, lens) drawn from `seed`, the right one's
// mounting, and the lenses' distortion. `left`, `right`: the nominal rectified pair; *rgbd the
// nominal RGB-D camera (its reported distortion set here).
void BuildLitchiCameras(const LitchiRigConfig& config, std::uint64_t seed,
                        const RenderSize& stereo_size, const RenderSize& rgbd_size,
                        const CameraModel& left, const CameraModel& right, CameraModel* rgbd,
                        LitchiCamera* left_cam, LitchiCamera* right_cam, LitchiCamera* rgbd_cam);

}  // namespace silbench::sim
