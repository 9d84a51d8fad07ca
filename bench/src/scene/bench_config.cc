// Validate() of the bench-level configs: each part under its scene-file section, then the
// checks that join two parts.
#include <algorithm>
#include <cmath>
#include <string>

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/bench/scene/tube_bench_config.h"
#include "silbench/core/camera_model.h"
#include "silbench/core/config_error.h"
#include "silbench/sim/litchi_rig.h"

namespace silbench::bench {

using check::InRange;
using check::Number;

void CalibrationConfig::Validate() const {
  InRange("passes", passes, 0, 1000);
  check::Positive("speed", speed, 1.0);
}

void TubeBenchConfig::Validate() const {
  rig.Validate();
  ValidateSection("perception", pipeline);
  ValidateSection("perception.device", device);
  ValidateSection("perception.calibration", calibration);
  ValidateSection("scoring", scoring);
  ValidateSection("dataset", dataset);
  if (dataset.camera != DatasetCamera::kRgbd) {
    throw ConfigError("dataset.camera", std::string("must be one of rgbd, got '") +
                                            DatasetCameraName(dataset.camera) + "'");
  }
}

void TubeBenchConfig::ValidateDatasetRate() const {
  const double fps = rig.camera.fps;
  if (std::abs(fps / dataset.frame_stride - std::round(fps / dataset.frame_stride)) > 1e-9) {
    throw ConfigError("dataset.frame_stride",
                      "must divide camera.fps (" + Number(fps) +
                          ") so that sequences have a whole frame rate (MOTChallenge)");
  }
  if (fps / dataset.frame_stride < 1.0) {
    throw ConfigError("dataset.frame_stride", "must be at most camera.fps (" + Number(fps) +
                                                  "): dataset frames come at fps / stride >= 1 Hz");
  }
}

perception::PipelineCamera PipelineCameraOf(const sim::CameraConfig& camera) {
  return {camera.fps, camera.width, camera.height};
}

void PickingScoringConfig::Validate() const {
  check::Positive("r1", r1, 1.0);
  InRange("r2", r2, r1, 1.0);
  InRange("type_b_offset", type_b_offset, 0.0, 1.0);
  InRange("second_cut_stroke", second_cut_stroke, 0.0, 0.5);
}

SceneDepthRange DepthRangeOf(const LitchiBenchConfig& config) {
  const sim::ClusterConfig& c = config.world.cluster;
  const sim::StereoRigConfig& s = config.rig.stereo;
  // The anchors' depths: the one cluster's, or those of the orchard's tree.
  const auto [lo, hi] = config.orchard.enabled ? sim::OrchardAnchorDepths(config.orchard)
                                               : std::make_pair(c.anchor.y(), c.anchor.y());
  SceneDepthRange r;
  r.near_m = lo - s.position.y() - c.Reach();
  r.far_m = hi - s.position.y() + c.Reach();
  r.point_near_m = lo - s.position.y() - c.PickingPointReach();
  r.point_far_m = hi - s.position.y() + c.PickingPointReach();
  r.fx_baseline = s.fx * s.baseline;
  return r;
}

namespace {

// "[256, 512) px (0.78 to 1.56 m)"
std::string DisparitiesText(const SceneDepthRange& r, int lo, int hi) {
  return "[" + std::to_string(lo) + ", " + std::to_string(hi) + ") px (" +
         Number(r.fx_baseline / hi) + " to " +
         (lo > 0 ? Number(r.fx_baseline / lo) + " m" : std::string("infinity")) + ")";
}

}  // namespace

void LitchiBenchConfig::ResolveDisparityRange() {
  ValidateSection("cluster", world.cluster);
  if (orchard.enabled) ValidateSection("orchard", orchard);
  rig.Validate();
  const SceneDepthRange r = DepthRangeOf(*this);
  const double closest = std::max(r.near_m, 0.05);
  if (r.point_near_m <= 0.05) {
    throw ConfigError("cluster.anchor",
                      "the cluster reaches to " + Number(r.near_m) +
                          " m in front of the stereo rig (stereo.position): it must hang in "
                          "front of the cameras, with its picking point at least 0.05 m away");
  }
  perception::SgbmConfig& g = picking.sgbm;
  constexpr int kStep = 16;  // OpenCV's num_disparities granularity
  if (sgbm_min_disparity_auto) {
    const double lo = r.Disparity(r.far_m);
    g.min_disparity = static_cast<int>(std::floor(lo / kStep)) * kStep;
  }
  if (sgbm_num_disparities_auto) {
    const double hi = r.Disparity(closest);
    g.num_disparities =
        std::max(kStep, static_cast<int>(std::ceil((hi - g.min_disparity) / kStep)) * kStep);
  }
  ValidateSection("picking", picking);
  // The range searched must contain every disparity P' can have: outside it SGBM matches nothing
  // (or something else) and the stereo path would fail silently.
  const int lo = g.min_disparity, hi = g.min_disparity + g.num_disparities;
  const double need_lo = r.Disparity(r.point_far_m), need_hi = r.Disparity(r.point_near_m);
  if (need_lo < lo || need_hi > hi) {
    const char* key = need_lo < lo ? "picking.sgbm_min_disparity" : "picking.sgbm_num_disparities";
    throw ConfigError(key, "the SGBM search " + DisparitiesText(r, lo, hi) +
                               " cannot contain the picking point's depths " +
                               Number(r.point_near_m) + " to " + Number(r.point_far_m) +
                               " m from the stereo rig (disparities " + Number(need_lo) + " to " +
                               Number(need_hi) +
                               " px): widen it, or say auto for both keys (derived from the "
                               "scene's depth range)");
  }
}

void LitchiBenchConfig::ResolvePixelScales() {
  if (!pixel_scale_auto) {
    picking.stereo_pixel_scale = picking.rgbd_pixel_scale = pixel_scale;
    return;
  }
  constexpr double kReferencePxPerM = 3636.0 / 1.0;  // fx / depth of the reference view
  // The anchor's depth: the one cluster's, or the middle of the orchard's.
  const auto [lo, hi] = orchard.enabled
                            ? sim::OrchardAnchorDepths(orchard)
                            : std::make_pair(world.cluster.anchor.y(), world.cluster.anchor.y());
  const double stereo_depth = 0.5 * (lo + hi) - rig.stereo.position.y();
  const double rgbd_depth = 0.5 * (lo + hi) - rig.rgbd.position.y();
  const double rgbd_fx = IntrinsicsFromHfov(rig.rgbd.width, rig.rgbd.height, rig.rgbd.hfov_deg).fx;
  if (!(stereo_depth > 0.05) || !(rgbd_depth > 0.05)) {
    throw ConfigError("cluster.anchor",
                      "must lie at least 0.05 m in front of both the stereo rig and the RGB-D "
                      "camera (they look along +y) for picking.pixel_scale: auto");
  }
  picking.stereo_pixel_scale = rig.stereo.fx / stereo_depth / kReferencePxPerM;
  picking.rgbd_pixel_scale = rgbd_fx / rgbd_depth / kReferencePxPerM;
}

perception::DetectorConfig PrepositionConfig::DefaultClusterDetector() {
  perception::DetectorConfig d;
  d.onnx.input_size = 640;  // the litchi models'
  perception::ClassicalDetectorConfig& c = d.classical;
  c.hue_min = 170.0;  // wraps through 0: ripe litchi red
  c.hue_max = 12.0;
  c.sat_min = 90.0;
  c.sat_max = 255.0;
  c.val_min = 35.0;
  c.val_max = 255.0;
  c.open_px = 3;
  c.close_px = 15;  // joins a cluster's fruits (a 35 mm fruit is ~45 px at 3 m) into one region
  c.min_area_px = 400.0;
  c.max_area_fraction = 0.2;
  c.min_aspect = 0.2;
  c.max_aspect = 5.0;
  return d;
}

void PrepositionConfig::Validate() const {
  ValidateSection("detector", detector);
  pairing.Validate();
  InRange("match_iou", match_iou, 0.05, 1.0);
  check::RangeWithin("rgbd_distances", rgbd_distances, 0.3, 10.0);
}

perception::DetectorConfig FruitTrackConfig::DefaultFruitDetector() {
  perception::DetectorConfig d;
  d.kind = perception::DetectorKind::kOnnx;  // the shipped litchi model (scene_loader.h)
  d.classical = perception::FruitDetectorConfig::DefaultRipe();
  d.kind = perception::DetectorKind::kOnnx;  // the shipped litchi model's clusters
  d.onnx.input_size = 640;                   // the litchi models' (fruits of 15-50 px need it)
  return d;
}

perception::FruitDetectorConfig FruitTrackConfig::ClassicalFruits(
    const perception::FruitSplitConfig& split, double scale) const {
  perception::FruitDetectorConfig f;
  f.ripe = detector.classical;
  f.ripe.class_id = perception::kRipeFruit;
  f.half_mature_enabled = half_mature_enabled;
  f.half_mature = half_mature;
  f.half_mature.class_id = perception::kHalfMatureFruit;
  f.split = split.Scaled(scale);
  return f;
}

perception::ByteTrackConfig FruitTrackConfig::PaperTracker() {
  perception::ByteTrackConfig t;
  t.track_thresh = 0.5;
  t.new_track_thresh = 0.6;
  t.match_thresh = 0.5;
  t.track_buffer = 30;
  return t;
}

void FruitTrackConfig::Validate() const {
  InRange("distance", distance, 0.3, 10.0);
  InRange("height", height, 0.1, 20.0);
  check::RangeWithin("span", span, -10.0, 10.0);
  InRange("speed", speed, 0.01, 5.0);
  InRange("fps", fps, 1.0, 120.0);
  InRange("breeze", breeze, 0.0, 1.0);
  InRange("breeze_time", breeze_time, 0.05, 60.0);
  ValidateSection("detector", detector);
  if (half_mature_enabled) ValidateSection("detector.half_mature", half_mature);
  ValidateSection("tracker", tracker);
  InRange("min_box_area", min_box_area, 0.0, 1e6);
  if (score_thresholds.empty()) throw ConfigError("score_thresholds", "needs at least one");
  for (const double t : score_thresholds) InRange("score_thresholds", t, 0.0, 1.0);
  InRange("min_visibility", min_visibility, 0.0, 1.0);
  const double frames = (span.max - span.min) / speed * fps;
  if (frames > 100000.0) {
    throw ConfigError("span", "the drive (span / speed * fps) would be " +
                                  std::to_string(static_cast<long long>(frames)) +
                                  " frames; at most 100000");
  }
}

void LitchiBenchConfig::Validate() const {
  world.Validate();
  ValidateSection("fruit_track", fruit_track);
  if (orchard.enabled) {
    ValidateSection("orchard", orchard);
    const int clusters =
        orchard.anchors.empty() ? orchard.clusters : static_cast<int>(orchard.anchors.size());
    const double spacing = 2.0 * world.cluster.Reach();
    sim::CheckAnchorSpacing(orchard, spacing);
    if (orchard.anchors.empty() && clusters > sim::OrchardCapacity(orchard, spacing)) {
      throw ConfigError("orchard.clusters",
                        "must be at most " +
                            std::to_string(sim::OrchardCapacity(orchard, spacing)) +
                            ": clusters hang two cluster reaches (" + Number(spacing) +
                            " m) apart, and the crown (crown_width x crown_depth x crown_height " +
                            Number(orchard.crown_width) + " x " + Number(orchard.crown_depth) +
                            " x " + Number(orchard.crown_height) +
                            " m) holds no more; make it larger or the clusters smaller");
    }
    if (clusters * world.cluster.fruits_max > sim::kMaxSceneFruits) {
      throw ConfigError(orchard.anchors.empty() ? "orchard.clusters" : "orchard.anchors",
                        std::to_string(clusters) + " clusters of up to " +
                            std::to_string(world.cluster.fruits_max) +
                            " fruits (cluster.fruits_max) exceed the 999 fruits a scene can "
                            "have");
    }
  }
  rig.Validate();
  ValidateSection("picking", picking);
  ValidateSection("picking", scoring);
  const perception::SgbmConfig& sgbm = picking.sgbm;
  if (rig.stereo.width <= sgbm.min_disparity + sgbm.num_disparities + 100) {
    throw ConfigError("picking.sgbm_num_disparities",
                      "sgbm_min_disparity + sgbm_num_disparities must leave room in stereo.width");
  }
  ValidateSection("preposition", preposition);
  ValidateSection("dataset", dataset);
}

double FruitSplitReferenceDistance() {
  return sim::ClusterConfig{}.anchor.y() - sim::LitchiRgbdConfig{}.position.y();
}

}  // namespace silbench::bench
