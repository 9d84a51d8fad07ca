#include "litchi_camera.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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

}  // namespace silbench::sim
