#include "litchi_camera.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "silbench/core/random.h"
#include "silbench/core/units.h"
#include "silbench/sim/litchi_rig_config.h"
#include "silbench/sim/render/imager.h"

namespace silbench::sim {

CameraIntrinsics LitchiPinhole(const render::ColourCameraConfig& camera,
                               const CameraIntrinsics& lens) {
  if (camera.imaging == render::Imaging::kIdeal || !camera.lens_distortion) {
    CameraIntrinsics k = lens;
    k.distortion = {};
    return k;
  }
  return render::PinholeRenderIntrinsics(lens);
}

void LitchiCamera::Build(const CameraIntrinsics& lens, const RenderSize& render) {
  as_built.intrinsics = lens;
  CameraIntrinsics k = LitchiPinhole(config, lens);
  if (k.width > render.width || k.height > render.height) {
    throw std::logic_error("LitchiCamera: a pinhole of " + std::to_string(k.width) + " x " +
                           std::to_string(k.height) + " px does not fit its renderer");
  }
  k.cx += (render.width - k.width) / 2;
  k.cy += (render.height - k.height) / 2;
  k.width = render.width;
  k.height = render.height;
  pinhole.intrinsics = k;
  pinhole.X_WC = as_built.X_WC;
  const bool same = k.width == lens.width && k.height == lens.height && !lens.HasDistortion() &&
                    k.cx == lens.cx && k.cy == lens.cy;
  warped = !same;
  warp_.reset();
}

const render::LensWarp& LitchiCamera::Warp() const {
  if (!warp_) warp_ = render::SharedLensWarp(as_built.intrinsics, pinhole.intrinsics);
  return *warp_;
}

namespace {

// The pinhole view as the sensor exposes it: at once (a global shutter, or a camera at rest), or
// in bands of rows, each drawn with the camera where it was when those rows were exposed (a
// rolling shutter: enough bands that the camera moves at most a pixel of a point 0.5 m away
// between two).
void DrawExposed(const LitchiCamera& cam, render::Renderer& renderer, const StillShot& shot,
                 const render::Lighting& light, render::RenderOutput* drawn) {
  const double readout_s = cam.config.rolling_shutter_ms * 1e-3;
  const CameraIntrinsics& k = cam.pinhole.intrinsics;
  const double skew_px = shot.velocity_W.norm() * readout_s * k.fx / 0.5;
  if (!(skew_px > 0.0)) {
    renderer.Render(cam.pinhole, shot.near, shot.far, *shot.items, light, shot.request, drawn);
    return;
  }
  const int bands = std::clamp(static_cast<int>(std::ceil(skew_px)), 2, 32);
  if (shot.request.rgb) drawn->rgb = ImageRgb8(k.width, k.height, 3);
  if (shot.request.depth) drawn->depth = DepthImage(k.width, k.height, 1);
  if (shot.request.ids) drawn->ids = IdImage(k.width, k.height, 1);
  for (int b = 0; b < bands; ++b) {
    render::RenderRequest band = shot.request;
    band.rows = {b * k.height / bands, (b + 1) * k.height / bands};
    const double row = 0.5 * (band.rows.begin + band.rows.end);
    CameraModel at = cam.pinhole;
    at.X_WC.translation() += shot.velocity_W * (readout_s * (row / k.height - 0.5));
    renderer.Render(at, shot.near, shot.far, *shot.items, light, band, drawn);
  }
}

}  // namespace

render::RenderOutput ShootStill(const LitchiCamera& cam, render::Renderer& renderer,
                                const StillShot& shot, const render::NoiseBank& bank,
                                std::uint64_t noise_seed, bool metered,
                                render::ExposureSetting* setting, ImageRgb8* clean) {
  const render::ColourCameraConfig& c = cam.config;
  render::Lighting light = *shot.light;
  if (!metered) {
    render::RenderOutput probe;
    if (c.exposure_mode != render::ExposureMode::kManual) {
      renderer.Render(cam.pinhole, shot.near, shot.far, *shot.items, light,
                      render::RenderRequest{true, false, false, {}}, &probe);
    }
    *setting = render::StillExposure(c, shot.illuminance_lux, probe.rgb);
  }
  const auto scale =
      static_cast<float>(render::ExposureScale(c.imager, shot.illuminance_lux, *setting));
  light.sun_color *= scale;
  light.ambient *= scale;
  render::RenderOutput drawn;
  DrawExposed(cam, renderer, shot, light, &drawn);
  render::ApplyPsf(c.psf_sigma_px, &drawn.rgb);
  render::RenderOutput out;
  if (cam.warped) {
    const render::LensWarp& warp = cam.Warp();
    if (shot.request.rgb) warp.Rgb(drawn.rgb, &out.rgb);
    if (shot.request.depth) warp.Depth(drawn.depth, &out.depth);
    if (shot.request.ids) warp.Ids(drawn.ids, &out.ids);
  } else {
    out = std::move(drawn);
  }
  if (clean) *clean = out.rgb;
  if (out.rgb.data.empty()) return out;
  const std::array<std::uint16_t, 256> sigma =
      render::NoiseSigmaQ8(c.imager, setting->gain, c.rgb_noise_std);
  if (c.bayer) {  // one sample per pixel, its noise, then the camera's interpolation
    ImageRgb8 raw = render::BayerMosaic(out.rgb);
    if (sigma[255] > 0)
      render::ApplyImagerNoise(sigma, bank.GaussianQ12(noise_seed, raw.data.size()), &raw);
    out.rgb = render::Demosaic(raw);
  } else if (sigma[255] > 0) {
    render::ApplyImagerNoise(sigma, bank.GaussianQ12(noise_seed, out.rgb.data.size()), &out.rgb);
  }
  return out;
}

namespace {
constexpr std::uint64_t kStereoErrorStream = 0x63616c65;  // "cale"
constexpr std::uint64_t kToleranceStream = 0x746f6c65;    // "tole"
}  // namespace

// The cameras as built: with ideal imaging the nominal pair (the right one with the explicit
// mounting error) and RGB-D camera; with physical imaging each stereo camera also with its
// tolerances (focal length, centre, lens), the right one's mounting, and the lenses'
// distortion.
void BuildLitchiCameras(const LitchiRigConfig& config, std::uint64_t seed,
                        const RenderSize& stereo_size, const RenderSize& rgbd_size,
                        const CameraModel& left, const CameraModel& right, CameraModel* rgbd_model,
                        LitchiCamera* left_cam_out, LitchiCamera* right_cam_out,
                        LitchiCamera* rgbd_cam_out) {
  LitchiCamera& left_cam = *left_cam_out;
  LitchiCamera& right_cam = *right_cam_out;
  LitchiCamera& rgbd_cam = *rgbd_cam_out;
  CameraModel& rgbd = *rgbd_model;
  const StereoRigConfig& s = config.stereo;
  left_cam.config = right_cam.config = s.camera;
  left_cam.nominal = left_cam.as_built = left;
  right_cam.nominal = right_cam.as_built = right;
  if (s.error_rotation_deg > 0.0 || s.error_translation > 0.0) {
    std::mt19937_64 rng(StreamSeed(seed, kStereoErrorStream));
    std::normal_distribution<double> n01(0.0, 1.0);
    Eigen::Vector3d axis(n01(rng), n01(rng), n01(rng));
    Eigen::Vector3d shift(n01(rng), n01(rng), n01(rng));
    const Eigen::AngleAxisd err(s.error_rotation_deg * kPi / 180.0, axis.normalized());
    right_cam.as_built.X_WC.linear() = right.X_WC.linear() * err.toRotationMatrix();
    right_cam.as_built.X_WC.translation() += shift.normalized() * s.error_translation;
  }
  CameraIntrinsics left_lens = left.intrinsics, right_lens = right.intrinsics;
  if (left_cam.physical()) {
    const StereoTolerancesConfig& t = s.tolerances;
    std::mt19937_64 rng(StreamSeed(seed, kToleranceStream));
    std::normal_distribution<double> n01(0.0, 1.0);
    const auto draw = [&](double sd) { return sd * std::clamp(n01(rng), -3.0, 3.0); };
    for (CameraIntrinsics* k : {&left_lens, &right_lens}) {
      const double f = 1.0 + draw(t.focal);
      k->fx *= f;
      k->fy *= f;
      k->cx += draw(t.principal_point_px);
      k->cy += draw(t.principal_point_px);
      std::array<double, 5> d = s.camera.distortion;
      d[0] += draw(t.k1);
      d[2] += draw(t.decentering);
      d[3] += draw(t.decentering);
      if (s.camera.lens_distortion) k->distortion = d;
    }
    const double r = t.rotation_deg * kPi / 180.0;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(draw(r), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(draw(r), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(draw(r), Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    right_cam.as_built.X_WC.linear() = right_cam.as_built.X_WC.linear() * R;
    const Eigen::Vector3d shift(draw(t.translation_m), draw(t.translation_m),
                                draw(t.translation_m));
    right_cam.as_built.X_WC.translation() += right.X_WC.linear() * shift;
  }
  left_cam.Build(left_lens, stereo_size);
  right_cam.Build(right_lens, stereo_size);
  const render::ColourCameraConfig& rc = config.rgbd.camera;
  rgbd_cam.config = rc;
  rgbd_cam.nominal = rgbd_cam.as_built = rgbd;
  CameraIntrinsics rgbd_lens = rgbd.intrinsics;
  if (rgbd_cam.physical() && rc.lens_distortion) {
    rgbd_lens.distortion = rc.distortion;
    if (rc.reports_distortion) rgbd.intrinsics.distortion = rc.distortion;
  }
  rgbd_cam.Build(rgbd_lens, rgbd_size);
}

}  // namespace silbench::sim
