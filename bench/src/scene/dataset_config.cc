#include "silbench/bench/scene/dataset_config.h"

namespace silbench::bench {

using check::InRange;
using check::RangeWithin;

const char* LightModeName(LightMode mode) {
  switch (mode) {
    case LightMode::kSunny:
      return "sunny";
    case LightMode::kCloudy:
      return "cloudy";
    case LightMode::kBacklit:
      return "backlit";
  }
  return "?";
}

const char* DatasetCameraName(DatasetCamera camera) {
  switch (camera) {
    case DatasetCamera::kRgbd:
      return "rgbd";
    case DatasetCamera::kLeft:
      return "left";
    case DatasetCamera::kRight:
      return "right";
  }
  return "?";
}

const char* LowVisibilityName(LowVisibility policy) {
  return policy == LowVisibility::kFlag ? "flag" : "drop";
}

const char* AugmentModeName(AugmentMode mode) {
  return mode == AugmentMode::kExpand ? "expand" : "random";
}

void DatasetConfig::Validate() const {
  if (class_name.empty() || class_name.find_first_of(" \t\n:\"'") != std::string::npos) {
    throw ConfigError("class_name", "must be a non-empty word (no spaces, quotes or ':')");
  }
  InRange("frames_per_sequence", frames_per_sequence, 1, 10000);
  InRange("frame_stride", frame_stride, 1, 1000);
  InRange("views_per_cluster", views_per_cluster, 1, 1000);
  InRange("min_visible_fraction", min_visible_fraction, 0.0, 1.0);
  InRange("min_visible_pixels", min_visible_pixels, 1, 1 << 24);
  const std::string r = "randomize";
  const DatasetRandomization& z = randomize;
  if (z.lighting.modes.empty()) {
    throw ConfigError(r + ".lighting.modes", "must list at least one of sunny, cloudy, backlit");
  }
  RangeWithin(r + ".lighting.intensity", z.lighting.intensity, 0.0, 4.0);
  RangeWithin(r + ".lighting.warmth", z.lighting.warmth, -0.5, 0.5);
  InRange(r + ".colors.target_jitter", z.colors.target_jitter, 0.0, 1.0);
  RangeWithin(r + ".colors.background_value", z.colors.background_value, 0.0, 1.0);
  RangeWithin(r + ".textures.scale", z.textures.scale, 0.05, 20.0);
  RangeWithin(r + ".belt_speed.speed", z.belt_speed.speed, 0.0, 1.0);
  RangeWithin(r + ".targets.diameter", z.targets.diameter, 0.005, 0.3);
  RangeWithin(r + ".targets.spacing", z.targets.spacing, 0.0, 5.0);
  InRange(r + ".targets.lateral", z.targets.lateral, 0.0, 2.0);
  InRange(r + ".camera_pose.position", z.camera_pose.position, 0.0, 1.0);
  InRange(r + ".camera_pose.look_at", z.camera_pose.look_at, 0.0, 1.0);
  InRange(r + ".distractors.min", z.distractors.min, 0, 50);
  InRange(r + ".distractors.max", z.distractors.max, z.distractors.min, 50);
  InRange(r + ".occluders.min", z.occluders.min, 0, 20);
  InRange(r + ".occluders.max", z.occluders.max, z.occluders.min, 20);
  RangeWithin(r + ".sensor_noise.rgb_std", z.sensor_noise.rgb_std, 0.0, 50.0);
  RangeWithin(r + ".sensor_noise.depth_subpixel", z.sensor_noise.depth_subpixel, 0.0, 2.0);
  RangeWithin(r + ".sensor_noise.exposure_ms", z.sensor_noise.exposure_ms, 0.1, 100.0);
  const std::string a = "augment";
  const DatasetAugmentation& g = augment;
  InRange(a + ".motion_blur.probability", g.motion_blur.probability, 0.0, 1.0);
  RangeWithin(a + ".motion_blur.length_px", g.motion_blur.length_px, 1.0, 101.0);
  RangeWithin(a + ".motion_blur.angle_deg", g.motion_blur.angle_deg, -180.0, 180.0);
  InRange(a + ".copy_cut.probability", g.copy_cut.probability, 0.0, 1.0);
  InRange(a + ".copy_cut.count", g.copy_cut.count, 1, 20);
  RangeWithin(a + ".copy_cut.size", g.copy_cut.size, 0.01, 1.0);
  RangeWithin(a + ".copy_cut.grey", g.copy_cut.grey, 0.0, 255.0);
  InRange(a + ".brightness.probability", g.brightness.probability, 0.0, 1.0);
  RangeWithin(a + ".brightness.factor", g.brightness.factor, 0.0, 4.0);
  InRange(a + ".sharpen.probability", g.sharpen.probability, 0.0, 1.0);
  RangeWithin(a + ".sharpen.strength", g.sharpen.strength, 0.0, 5.0);
}

}  // namespace silbench::bench
