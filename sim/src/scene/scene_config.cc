#include "silbench/sim/scene/scene_config.h"

#include <cmath>
#include <random>
#include <sstream>

#include "silbench/core/random.h"
#include "silbench/sim/scene/litchi_config.h"

namespace silbench::sim {
namespace {

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void CheckRange(const std::string& key, double v, double lo, double hi) {
  if (!std::isfinite(v)) throw ConfigError{key, "must be a finite number, got " + Num(v)};
  if (v < lo || v > hi) {
    throw ConfigError{key, "must be in [" + Num(lo) + ", " + Num(hi) + "], got " + Num(v)};
  }
}

void CheckPositive(const std::string& key, double v, double hi) {
  if (!std::isfinite(v)) throw ConfigError{key, "must be a finite number, got " + Num(v)};
  if (!(v > 0.0) || v > hi) {
    throw ConfigError{key, "must be in (0, " + Num(hi) + "], got " + Num(v)};
  }
}

void CheckColor(const std::string& key, const Eigen::Vector3d& c) {
  for (int i = 0; i < 3; ++i) CheckRange(key + "[" + std::to_string(i) + "]", c[i], 0.0, 1.0);
}

void CheckVector(const std::string& key, const Eigen::Vector3d& v, double bound) {
  for (int i = 0; i < 3; ++i) CheckRange(key + "[" + std::to_string(i) + "]", v[i], -bound, bound);
}

void CheckDepthNoise(const std::string& p, const DepthNoiseConfig& d) {
  CheckPositive(p + ".baseline", d.baseline, 1.0);
  CheckRange(p + ".hfov_deg", d.hfov_deg, 10.0, 150.0);
  CheckRange(p + ".subpixel", d.subpixel, 0.0, 2.0);
  CheckRange(p + ".quantization", d.quantization, 0.0, 0.1);
  CheckRange(p + ".min_range", d.min_range, 0.0, 100.0);
  CheckRange(p + ".max_range", d.max_range, d.min_range, 65.0);
  CheckRange(p + ".edge_jump", d.edge_jump, 0.0, 10.0);
}

void CheckTube(const std::string& key, const TargetSpec& t, const BeltConfig& belt, bool check_x) {
  if (check_x) CheckRange(key + ".x", t.x, -1e4, 0.5 * belt.length);
  CheckRange(key + ".y", t.y, -0.5 * belt.width, 0.5 * belt.width);
  CheckRange(key + ".diameter", t.diameter, 0.005, 0.5);
  CheckRange(key + ".height", t.height, 0.01, 2.0);
  CheckRange(key + ".mass", t.mass, 0.001, 50.0);
  CheckColor(key + ".color", t.color);
  if (std::abs(t.y) + 0.5 * t.diameter > 0.5 * belt.width) {
    throw ConfigError{key + ".y", "the tube (y " + Num(t.y) + ", diameter " + Num(t.diameter) +
                                      ") does not fit on the belt (width " + Num(belt.width) + ")"};
  }
}

}  // namespace

Eigen::Matrix4d PropMatrix(const PropConfig& prop) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(prop.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(prop.pitch_deg * kDeg, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  X.block<3, 3>(0, 0) = R * prop.size.asDiagonal();
  X.block<3, 1>(0, 3) = prop.position;
  return X;
}

static void ValidatePerception(const PerceptionSettings& perception);

void SceneConfig::Validate() const {
  CheckRange("physics.rate_hz", physics.rate_hz, 240.0, 10000.0);
  CheckRange("physics.gravity", physics.gravity, 0.0, 100.0);

  CheckRange("belt.length", belt.length, 1.0, 20.0);
  CheckRange("belt.width", belt.width, 0.05, 5.0);
  CheckRange("belt.thickness", belt.thickness, 0.05, 1.0);
  CheckRange("belt.top_z", belt.top_z, belt.thickness, 5.0);
  CheckRange("belt.speed", belt.speed, 0.0, 1.0);
  CheckRange("belt.ramp_time", belt.ramp_time, 0.0, 60.0);
  CheckRange("belt.ripple_amplitude", belt.ripple_amplitude, 0.0, 0.1);
  CheckRange("belt.ripple_frequency", belt.ripple_frequency, 0.0, 100.0);
  CheckRange("belt.friction", belt.friction, 0.0, 2.0);
  CheckRange("belt.restitution", belt.restitution, 0.0, 1.0);
  CheckColor("belt.color", belt.color);
  CheckColor("belt.frame_color", belt.frame_color);
  CheckPositive("belt.texture_tile", belt.texture_tile, 100.0);
  if (belt.asset.empty()) throw ConfigError{"belt.asset", "must name a glTF file"};

  CheckRange("encoder.pulses_per_metre", encoder.pulses_per_metre, 1.0, 1e7);
  CheckRange("encoder.window", encoder.window, 1.0 / physics.rate_hz, 10.0);

  CheckRange("targets.count", targets.count, 0, 100000);
  CheckRange("targets.spacing", targets.spacing, 0.05, 100.0);
  CheckRange("targets.first_x", targets.first_x, -1e4, 0.5 * belt.length);
  CheckRange("targets.spacing_jitter", targets.spacing_jitter, 0.0, 0.5 * targets.spacing);
  CheckRange("targets.friction", targets.friction, 0.0, 2.0);
  if (targets.asset.empty()) throw ConfigError{"targets.asset", "must name a glTF file"};
  CheckTube("targets.tube", targets.tube, belt, false);
  if (targets.tube.diameter + 0.01 + targets.spacing_jitter > targets.spacing) {
    throw ConfigError{"targets.spacing", "must exceed the tube diameter " +
                                             Num(targets.tube.diameter) + " by 1 cm, got " +
                                             Num(targets.spacing)};
  }
  for (std::size_t i = 0; i < targets.list.size(); ++i) {
    CheckTube("targets.list[" + std::to_string(i) + "]", targets.list[i], belt, true);
  }

  CheckRange("beam_sensor.x", beam_sensor.x, -0.5 * belt.length, 0.5 * belt.length);
  if (!std::isfinite(beam_sensor.response_delay_ms) || beam_sensor.response_delay_ms < 0.0 ||
      beam_sensor.response_delay_ms >= 10.0) {
    throw ConfigError{
        "beam_sensor.response_delay_ms",
        "must be in [0, 10) (A0620 response < 10 ms), got " + Num(beam_sensor.response_delay_ms)};
  }
  CheckRange("beam_sensor.jitter_ms", beam_sensor.jitter_ms, 0.0,
             2.0 * beam_sensor.response_delay_ms);
  if (beam_sensor.response_delay_ms + 0.5 * beam_sensor.jitter_ms >= 10.0) {
    throw ConfigError{"beam_sensor.jitter_ms", "delay + jitter/2 must stay below 10 ms"};
  }
  CheckRange("beam_sensor.debounce_ms", beam_sensor.debounce_ms, 0.0,
             beam_sensor.response_delay_ms);
  CheckRange("beam_sensor.overhang", beam_sensor.overhang, 0.0, 2.0);
  if (beam_sensor.beams.empty()) throw ConfigError{"beam_sensor.beams", "needs at least one beam"};
  for (std::size_t i = 0; i < beam_sensor.beams.size(); ++i) {
    const std::string k = "beam_sensor.beams[" + std::to_string(i) + "]";
    CheckRange(k + ".z", beam_sensor.beams[i].z, 0.001, 2.0);
    CheckRange(k + ".dx", beam_sensor.beams[i].dx, -0.5, 0.5);
  }

  CheckVector("camera.position", camera.position, 100.0);
  CheckVector("camera.look_at", camera.look_at, 100.0);
  CheckVector("camera.up", camera.up, 100.0);
  if ((camera.look_at - camera.position).norm() < 1e-6) {
    throw ConfigError{"camera.look_at", "must differ from camera.position"};
  }
  if ((camera.look_at - camera.position).normalized().cross(camera.up).norm() < 1e-6) {
    throw ConfigError{"camera.up", "must not be parallel to the viewing direction"};
  }
  CheckRange("camera.width", camera.width, 16, 4096);
  CheckRange("camera.height", camera.height, 16, 4096);
  CheckRange("camera.hfov_deg", camera.hfov_deg, 10.0, 150.0);
  CheckRange("camera.fps", camera.fps, 1.0, 1000.0);
  CheckRange("camera.first_frame_time", camera.first_frame_time, 0.0, 1e5);
  CheckRange("camera.exposure_ms", camera.exposure_ms, 0.0, 1000.0 / camera.fps);
  CheckRange("camera.blur_subframes", camera.blur_subframes, 1, 64);
  CheckPositive("camera.blur_max_step_px", camera.blur_max_step_px, 100.0);
  CheckRange("camera.rgb_noise_std", camera.rgb_noise_std, 0.0, 50.0);
  CheckRange("camera.near", camera.near, 1e-3, 10.0);
  CheckRange("camera.far", camera.far, camera.near * 2.0, 1000.0);
  if (1e-3 * camera.exposure_ms * 0.5 > camera.first_frame_time) {
    throw ConfigError{"camera.first_frame_time", "must be at least half the exposure time"};
  }
  CheckDepthNoise("camera.depth", camera.depth);

  CheckVector("lighting.sun_direction", lighting.sun_direction, 1e3);
  if (lighting.sun_direction.norm() < 1e-9) {
    throw ConfigError{"lighting.sun_direction", "must not be the zero vector"};
  }
  for (int i = 0; i < 3; ++i) {
    CheckRange("lighting.sun_color[" + std::to_string(i) + "]", lighting.sun_color[i], 0.0, 4.0);
    CheckRange("lighting.ambient[" + std::to_string(i) + "]", lighting.ambient[i], 0.0, 4.0);
  }
  CheckColor("scenery.floor_color", scenery.floor_color);
  CheckColor("scenery.wall_color", scenery.wall_color);
  CheckRange("scenery.wall_y", scenery.wall_y, 0.5 * belt.width + 0.01, 100.0);
  if (scenery.box_asset.empty()) throw ConfigError{"scenery.box_asset", "must name a glTF file"};

  ValidatePerception(perception);
  dataset.Validate(false);
  if (std::abs(camera.fps / dataset.frame_stride - std::round(camera.fps / dataset.frame_stride)) >
      1e-9) {
    throw ConfigError{"dataset.frame_stride",
                      "must divide camera.fps (" + Num(camera.fps) +
                          ") so that sequences have a whole frame rate (MOTChallenge)"};
  }
  if (camera.fps / dataset.frame_stride < 1.0) {
    throw ConfigError{"dataset.frame_stride", "must be at most camera.fps (" + Num(camera.fps) +
                                                  "): dataset frames come at fps / stride >= 1 Hz"};
  }
}

static void ValidatePerception(const PerceptionSettings& perception) {
  const DetectorSettings& d = perception.detector;
  const std::string pd = "perception.detector.";
  CheckRange(pd + "hue_min", d.hue_min, 0.0, 180.0);
  CheckRange(pd + "hue_max", d.hue_max, 0.0, 180.0);
  CheckRange(pd + "sat_min", d.sat_min, 0.0, 255.0);
  CheckRange(pd + "sat_max", d.sat_max, d.sat_min, 255.0);
  CheckRange(pd + "val_min", d.val_min, 0.0, 255.0);
  CheckRange(pd + "val_max", d.val_max, d.val_min, 255.0);
  CheckRange(pd + "open_px", d.open_px, 0, 51);
  CheckRange(pd + "close_px", d.close_px, 0, 51);
  CheckRange(pd + "min_area_px", d.min_area_px, 1.0, 1e7);
  CheckPositive(pd + "max_area_fraction", d.max_area_fraction, 1.0);
  CheckPositive(pd + "min_aspect", d.min_aspect, 100.0);
  CheckRange(pd + "max_aspect", d.max_aspect, d.min_aspect, 100.0);
  CheckRange(pd + "min_score", d.min_score, 0.0, 1.0);
  CheckRange(pd + "min_depth", d.min_depth, 0.0, 100.0);
  CheckRange(pd + "max_depth", d.max_depth, d.min_depth, 100.0);
  const TrackerSettings& t = perception.tracker;
  const std::string pt = "perception.tracker.";
  CheckRange(pt + "track_thresh", t.track_thresh, 0.0, 1.0);
  CheckRange(pt + "low_thresh", t.low_thresh, 0.0, t.track_thresh);
  CheckRange(pt + "new_track_thresh", t.new_track_thresh, 0.0, 1.0);
  CheckRange(pt + "match_thresh", t.match_thresh, 0.0, 1.0);
  CheckRange(pt + "second_match_thresh", t.second_match_thresh, 0.0, 1.0);
  CheckRange(pt + "unconfirmed_match_thresh", t.unconfirmed_match_thresh, 0.0, 1.0);
  CheckRange(pt + "track_buffer", t.track_buffer, 1, 100000);
  const TriggerSettings& g = perception.trigger;
  if (!g.line.empty()) {
    if (g.line.size() != 4) {
      throw ConfigError{"perception.trigger.line", "must be [ax, ay, bx, by] in pixels"};
    }
    for (std::size_t i = 0; i < 4; ++i) {
      CheckRange("perception.trigger.line[" + std::to_string(i) + "]", g.line[i], -1e5, 1e5);
    }
    if (g.line[0] == g.line[2] && g.line[1] == g.line[3]) {
      throw ConfigError{"perception.trigger.line", "A and B must differ"};
    }
  }
  if (g.box != "kalman" && g.box != "detection") {
    throw ConfigError{"perception.trigger.box", "must be kalman or detection, got '" + g.box + "'"};
  }
  const DeviceSettings& dev = perception.device;
  CheckRange("perception.device.latency_ms", dev.latency_ms, 0.0, 10000.0);
  CheckRange("perception.device.jitter_ms", dev.jitter_ms, 0.0, 2.0 * dev.latency_ms);
  CheckPositive("perception.device.budget_ms", dev.budget_ms, 10000.0);
  CheckRange("perception.calibration.passes", perception.calibration.passes, 0, 1000);
  CheckPositive("perception.calibration.speed", perception.calibration.speed, 1.0);
}

std::vector<TargetSpec> ResolveTargets(const SceneConfig& config) {
  const TargetsConfig& t = config.targets;
  if (!t.list.empty()) return t.list;
  std::vector<TargetSpec> out;
  out.reserve(static_cast<std::size_t>(t.count));
  std::mt19937_64 rng(
      StreamSeed(config.seed, static_cast<std::uint64_t>(RandomStream::kTargetPlacement)));
  std::uniform_real_distribution<double> jitter(-0.5 * t.spacing_jitter, 0.5 * t.spacing_jitter);
  for (int i = 0; i < t.count; ++i) {
    TargetSpec s = t.tube;
    s.x = t.first_x - t.spacing * i + (t.spacing_jitter > 0.0 ? jitter(rng) : 0.0);
    out.push_back(s);
  }
  return out;
}

namespace {

void CheckRangeOf(const std::string& key, const Range& r, double lo, double hi) {
  CheckRange(key + ".min", r.min, lo, hi);
  CheckRange(key + ".max", r.max, r.min, hi);
}

void CheckIntRange(const std::string& key, int lo_value, int hi_value, int lo, int hi) {
  CheckRange(key + "_min", lo_value, lo, hi);
  CheckRange(key + "_max", hi_value, lo_value, hi);
}

}  // namespace

void LitchiSceneConfig::Validate() const {
  CheckRange("physics.rate_hz", physics.rate_hz, 240.0, 10000.0);
  CheckRange("physics.gravity", physics.gravity, 0.0, 100.0);
  const ClusterConfig& c = cluster;
  CheckVector("cluster.anchor", c.anchor, 100.0);
  CheckIntRange("cluster.fruits", c.fruits_min, c.fruits_max, 1, 40);
  CheckRangeOf("cluster.fruit_diameter", c.fruit_diameter, 0.005, 0.2);
  CheckRangeOf("cluster.fruit_mass", c.fruit_mass, 0.001, 1.0);
  CheckRange("cluster.fruit_irregularity", c.fruit_irregularity, 0.0, 0.3);
  CheckRangeOf("cluster.main_stem_length", c.main_stem_length, 0.01, 1.0);
  CheckRange("cluster.main_stem_diameter", c.main_stem_diameter, 0.0005, 0.05);
  CheckRange("cluster.main_stem_segments", c.main_stem_segments, 1, 20);
  CheckRangeOf("cluster.main_stem_tilt_deg", c.main_stem_tilt_deg, 0.0, 85.0);
  CheckRangeOf("cluster.azimuth_deg", c.azimuth_deg, -360.0, 360.0);
  CheckIntRange("cluster.primary_stalks", c.primary_stalks_min, c.primary_stalks_max, 1, 8);
  if (c.fruits_max < c.primary_stalks_min) {
    throw ConfigError{"cluster.fruits_max", "must be at least cluster.primary_stalks_min"};
  }
  CheckRangeOf("cluster.stalk_length", c.stalk_length, 0.005, 0.5);
  CheckRange("cluster.stalk_diameter", c.stalk_diameter, 0.0003, c.main_stem_diameter);
  CheckRange("cluster.stalk_segments", c.stalk_segments, 1, 10);
  CheckRangeOf("cluster.stalk_spread_deg", c.stalk_spread_deg, 0.0, 85.0);
  CheckRangeOf("cluster.pedicel_length", c.pedicel_length, 0.002, 0.1);
  CheckRange("cluster.pedicel_diameter", c.pedicel_diameter, 0.0002, c.stalk_diameter);
  CheckPositive("cluster.joint_stiffness", c.joint_stiffness, 1e3);
  CheckRange("cluster.joint_damping", c.joint_damping, 0.0, 10.0);
  CheckRange("cluster.wood_density", c.wood_density, 100.0, 3000.0);
  CheckRange("cluster.picking_offset", c.picking_offset, 0.0, c.main_stem_length.min);
  CheckIntRange("cluster.leaves", c.leaves_min, c.leaves_max, 0, 20);
  CheckRangeOf("cluster.leaf_length", c.leaf_length, 0.01, 0.5);
  CheckColor("cluster.fruit_color", c.fruit_color);
  CheckColor("cluster.stem_color", c.stem_color);
  CheckColor("cluster.leaf_color", c.leaf_color);
  CheckColor("cluster.branch_color", c.branch_color);
  CheckRange("cluster.color_variation", c.color_variation, 0.0, 0.5);
  CheckPositive("settle.max_time", settle.max_time, 600.0);
  CheckPositive("settle.kinetic_energy", settle.kinetic_energy, 1.0);
  CheckRange("settle.hold_time", settle.hold_time, 0.0, settle.max_time);
  CheckRange("settle.wind_force", settle.wind_force, 0.0, 10.0);
  CheckPositive("settle.wind_time", settle.wind_time, 100.0);
  CheckRange("settle.wind_until", settle.wind_until, 0.0, settle.max_time);
  CheckVector("stereo.position", stereo.position, 100.0);
  CheckRange("stereo.width", stereo.width, 16, 8192);
  CheckRange("stereo.height", stereo.height, 16, 8192);
  CheckPositive("stereo.fx", stereo.fx, 1e5);
  CheckPositive("stereo.fy", stereo.fy, 1e5);
  CheckPositive("stereo.baseline", stereo.baseline, 5.0);
  CheckRange("stereo.error_rotation_deg", stereo.error_rotation_deg, 0.0, 10.0);
  CheckRange("stereo.error_translation", stereo.error_translation, 0.0, 0.1);
  CheckRange("stereo.rgb_noise_std", stereo.rgb_noise_std, 0.0, 50.0);
  CheckVector("rgbd.position", rgbd.position, 100.0);
  CheckRange("rgbd.width", rgbd.width, 16, 8192);
  CheckRange("rgbd.height", rgbd.height, 16, 8192);
  CheckRange("rgbd.hfov_deg", rgbd.hfov_deg, 10.0, 150.0);
  CheckRange("rgbd.rgb_noise_std", rgbd.rgb_noise_std, 0.0, 50.0);
  CheckDepthNoise("rgbd.depth", rgbd.depth);
  CheckColor("background_color", background_color);
  const PickingSettings& k = picking;
  CheckRange("picking.histogram_smoothing", k.histogram_smoothing, 1, 64);
  CheckRange("picking.peak_separation", k.peak_separation, 1, 200);
  CheckRange("picking.kmeans_iterations", k.kmeans_iterations, 1, 1000);
  CheckPositive("picking.kmeans_epsilon", k.kmeans_epsilon, 100.0);
  CheckRange("picking.min_region_area", k.min_region_area, 0.0, 1e8);
  CheckPositive("picking.roi_width", k.roi_width, 5.0);
  CheckPositive("picking.roi_height", k.roi_height, 5.0);
  CheckRange("picking.harris_block", k.harris_block, 2, 31);
  if (k.harris_aperture != 1 && k.harris_aperture != 3 && k.harris_aperture != 5 &&
      k.harris_aperture != 7) {
    throw ConfigError{"picking.harris_aperture", "must be 1, 3, 5 or 7"};
  }
  CheckRange("picking.harris_k", k.harris_k, 0.0, 0.25);
  CheckPositive("picking.harris_quality", k.harris_quality, 1.0);
  CheckRange("picking.max_corners", k.max_corners, 1, 10000);
  CheckRange("picking.min_corner_distance", k.min_corner_distance, 0.0, 1000.0);
  CheckPositive("picking.circle_radius", k.circle_radius, 1000.0);
  CheckRange("picking.stem_threshold", k.stem_threshold, -1, 255);
  CheckPositive("picking.hough_rho", k.hough_rho, 100.0);
  CheckPositive("picking.hough_theta_deg", k.hough_theta_deg, 90.0);
  CheckRange("picking.hough_threshold", k.hough_threshold, 1, 100000);
  CheckRange("picking.hough_min_length", k.hough_min_length, 0.0, 10000.0);
  CheckRange("picking.hough_max_gap", k.hough_max_gap, 0.0, 10000.0);
  CheckRange("picking.canny_low", k.canny_low, 0.0, 1000.0);
  CheckRange("picking.canny_high", k.canny_high, k.canny_low, 1000.0);
  CheckRange("picking.midline_height", k.midline_height, 0.0, 3.0);
  CheckRange("picking.sgbm_min_disparity", k.sgbm_min_disparity, 0, 4096);
  CheckRange("picking.sgbm_num_disparities", k.sgbm_num_disparities, 16, 2048);
  if (k.sgbm_num_disparities % 16 != 0) {
    throw ConfigError{"picking.sgbm_num_disparities", "must be a multiple of 16"};
  }
  CheckRange("picking.sgbm_block_size", k.sgbm_block_size, 1, 31);
  if (k.sgbm_block_size % 2 == 0) throw ConfigError{"picking.sgbm_block_size", "must be odd"};
  CheckRange("picking.sgbm_uniqueness_ratio", k.sgbm_uniqueness_ratio, 0, 100);
  CheckRange("picking.sgbm_p1", k.sgbm_p1, 0, 10000);
  CheckRange("picking.sgbm_p2", k.sgbm_p2, k.sgbm_p1 + 1,
             32767.0 / (k.sgbm_block_size * k.sgbm_block_size));
  CheckRange("picking.sgbm_disp12_max_diff", k.sgbm_disp12_max_diff, -1, 4096);
  CheckRange("picking.sgbm_speckle_window", k.sgbm_speckle_window, 0, 100000);
  CheckRange("picking.sgbm_speckle_range", k.sgbm_speckle_range, 0, 1000);
  CheckRange("picking.sgbm_pre_filter_cap", k.sgbm_pre_filter_cap, 1, 63);
  if (k.sgbm_mode != "sgbm_3way" && k.sgbm_mode != "sgbm" && k.sgbm_mode != "hh") {
    throw ConfigError{"picking.sgbm_mode",
                      "must be sgbm_3way, sgbm or hh, got '" + k.sgbm_mode + "'"};
  }
  CheckRange("picking.disparity_window", k.disparity_window, 0, 50);
  if (stereo.width <= k.sgbm_min_disparity + k.sgbm_num_disparities + 100) {
    throw ConfigError{"picking.sgbm_num_disparities",
                      "sgbm_min_disparity + sgbm_num_disparities must leave room in stereo.width"};
  }
  CheckRange("picking.disparity_min_fraction", k.disparity_min_fraction, 0.0, 1.0);
  CheckRange("picking.disparity_max_spread", k.disparity_max_spread, 0.0, 100.0);
  CheckPositive("picking.r1", k.r1, 1.0);
  CheckRange("picking.r2", k.r2, k.r1, 1.0);
  CheckRange("picking.type_b_offset", k.type_b_offset, 0.0, 1.0);
  CheckRange("picking.fruit_radius_offset", k.fruit_radius_offset, 0.0, 0.1);
  dataset.Validate(true);
}

namespace {

void CheckOneOf(const std::string& key, const std::string& v,
                std::initializer_list<const char*> allowed) {
  std::string list;
  for (const char* a : allowed) {
    if (v == a) return;
    list += std::string(list.empty() ? "" : ", ") + a;
  }
  throw ConfigError{key, "must be one of " + list + ", got '" + v + "'"};
}

}  // namespace

void DatasetConfig::Validate(bool litchi) const {
  const std::string d = "dataset";
  if (litchi) {
    CheckOneOf(d + ".camera", camera, {"rgbd", "left", "right"});
  } else {
    CheckOneOf(d + ".camera", camera, {"rgbd"});
  }
  if (class_name.empty() || class_name.find_first_of(" \t\n:\"'") != std::string::npos) {
    throw ConfigError{d + ".class_name", "must be a non-empty word (no spaces, quotes or ':')"};
  }
  CheckRange(d + ".frames_per_sequence", frames_per_sequence, 1, 10000);
  CheckRange(d + ".frame_stride", frame_stride, 1, 1000);
  CheckRange(d + ".views_per_cluster", views_per_cluster, 1, 1000);
  CheckRange(d + ".min_visible_fraction", min_visible_fraction, 0.0, 1.0);
  CheckRange(d + ".min_visible_pixels", min_visible_pixels, 1, 1 << 24);
  CheckOneOf(d + ".low_visibility", low_visibility, {"drop", "flag"});
  const std::string r = d + ".randomize";
  const DatasetRandomization& z = randomize;
  if (z.lighting.modes.empty()) {
    throw ConfigError{r + ".lighting.modes", "must list at least one of sunny, cloudy, backlit"};
  }
  for (const std::string& m : z.lighting.modes) {
    CheckOneOf(r + ".lighting.modes", m, {"sunny", "cloudy", "backlit"});
  }
  CheckRangeOf(r + ".lighting.intensity", z.lighting.intensity, 0.0, 4.0);
  CheckRangeOf(r + ".lighting.warmth", z.lighting.warmth, -0.5, 0.5);
  CheckRange(r + ".colors.target_jitter", z.colors.target_jitter, 0.0, 1.0);
  CheckRangeOf(r + ".colors.background_value", z.colors.background_value, 0.0, 1.0);
  CheckRangeOf(r + ".textures.scale", z.textures.scale, 0.05, 20.0);
  CheckRangeOf(r + ".belt_speed.speed", z.belt_speed.speed, 0.0, 1.0);
  CheckRangeOf(r + ".targets.diameter", z.targets.diameter, 0.005, 0.3);
  CheckRangeOf(r + ".targets.spacing", z.targets.spacing, 0.0, 5.0);
  CheckRange(r + ".targets.lateral", z.targets.lateral, 0.0, 2.0);
  CheckRange(r + ".camera_pose.position", z.camera_pose.position, 0.0, 1.0);
  CheckRange(r + ".camera_pose.look_at", z.camera_pose.look_at, 0.0, 1.0);
  CheckRange(r + ".distractors.min", z.distractors.min, 0, 50);
  CheckRange(r + ".distractors.max", z.distractors.max, z.distractors.min, 50);
  CheckRange(r + ".occluders.min", z.occluders.min, 0, 20);
  CheckRange(r + ".occluders.max", z.occluders.max, z.occluders.min, 20);
  CheckRangeOf(r + ".sensor_noise.rgb_std", z.sensor_noise.rgb_std, 0.0, 50.0);
  CheckRangeOf(r + ".sensor_noise.depth_subpixel", z.sensor_noise.depth_subpixel, 0.0, 2.0);
  CheckRangeOf(r + ".sensor_noise.exposure_ms", z.sensor_noise.exposure_ms, 0.1, 100.0);
  const std::string a = d + ".augment";
  const DatasetAugmentation& g = augment;
  CheckOneOf(a + ".mode", g.mode, {"random", "expand"});
  CheckRange(a + ".motion_blur.probability", g.motion_blur.probability, 0.0, 1.0);
  CheckRangeOf(a + ".motion_blur.length_px", g.motion_blur.length_px, 1.0, 101.0);
  CheckRangeOf(a + ".motion_blur.angle_deg", g.motion_blur.angle_deg, -180.0, 180.0);
  CheckRange(a + ".copy_cut.probability", g.copy_cut.probability, 0.0, 1.0);
  CheckRange(a + ".copy_cut.count", g.copy_cut.count, 1, 20);
  CheckRangeOf(a + ".copy_cut.size", g.copy_cut.size, 0.01, 1.0);
  CheckRangeOf(a + ".copy_cut.grey", g.copy_cut.grey, 0.0, 255.0);
  CheckRange(a + ".brightness.probability", g.brightness.probability, 0.0, 1.0);
  CheckRangeOf(a + ".brightness.factor", g.brightness.factor, 0.0, 4.0);
  CheckRange(a + ".sharpen.probability", g.sharpen.probability, 0.0, 1.0);
  CheckRangeOf(a + ".sharpen.strength", g.sharpen.strength, 0.0, 5.0);
}

}  // namespace silbench::sim
