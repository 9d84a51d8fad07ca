// The litchi picking bench's scene schema: physics, cluster, orchard, settle, stereo, rgbd,
// picking, preposition and fruit_track, one field table per section. Private to the scene loader
// (scene_loader.cc reads the shared sections).
#include "error_source_schema.h"
#include "scene_schema.h"
#include "yaml_reader.h"

namespace silbench::bench::scene_schema {
namespace {

// A key that may say `auto` instead of a value of type T (*is_auto is set by what the key says,
// left alone when the key is absent).
template <typename T>
Field OrAuto(const char* name, T* out, bool* is_auto, const char* what) {
  return {name,
          [name, out, is_auto, what](YamlReader& r, const YAML::Node& m, const std::string& p) {
            const YAML::Node n = m[name];
            if (!n) return;
            *is_auto = n.IsScalar() && n.Scalar() == "auto";
            if (!*is_auto) r.Scalar(m, p, name, out, what);
          }};
}

void ReadPicking(YamlReader& r, const YAML::Node& n, LitchiBenchConfig* c) {
  perception::PickingConfig* k = &c->picking;
  PickingScoringConfig* s = &c->scoring;
  perception::KmeansHarrisConfig& m = k->method;
  perception::SgbmConfig& g = k->sgbm;
  ReadFields(r, n, "picking",
             {Int("histogram_smoothing", &m.histogram_smoothing),
              Int("peak_separation", &m.peak_separation),
              Int("kmeans_iterations", &m.kmeans_iterations),
              Num("kmeans_epsilon", &m.kmeans_epsilon),
              Num("min_region_area", &m.min_region_area),
              Num("roi_width", &m.roi_width),
              Num("roi_height", &m.roi_height),
              Int("harris_block", &m.harris_block),
              Int("harris_aperture", &m.harris_aperture),
              Num("harris_k", &m.harris_k),
              Num("harris_quality", &m.harris_quality),
              Int("max_corners", &m.max_corners),
              Num("min_corner_distance", &m.min_corner_distance),
              Num("circle_radius", &m.circle_radius),
              Int("stem_threshold", &m.stem_threshold),
              Num("hough_rho", &m.hough_rho),
              Num("hough_theta_deg", &m.hough_theta_deg),
              Int("hough_threshold", &m.hough_threshold),
              Num("hough_min_length", &m.hough_min_length),
              Num("hough_max_gap", &m.hough_max_gap),
              Num("canny_low", &m.canny_low),
              Num("canny_high", &m.canny_high),
              Num("midline_height", &k->midline_height),
              OrAuto("sgbm_min_disparity", &g.min_disparity, &c->sgbm_min_disparity_auto,
                     "an integer or auto"),
              OrAuto("sgbm_num_disparities", &g.num_disparities, &c->sgbm_num_disparities_auto,
                     "an integer or auto"),
              Int("sgbm_block_size", &g.block_size),
              Int("sgbm_uniqueness_ratio", &g.uniqueness_ratio),
              Int("sgbm_p1", &g.p1),
              Int("sgbm_p2", &g.p2),
              Int("sgbm_disp12_max_diff", &g.disp12_max_diff),
              Int("sgbm_speckle_window", &g.speckle_window),
              Int("sgbm_speckle_range", &g.speckle_range),
              Int("sgbm_pre_filter_cap", &g.pre_filter_cap),
              Pick("sgbm_mode", &g.mode,
                   {{"sgbm_3way", perception::SgbmMode::kSgbm3Way},
                    {"sgbm", perception::SgbmMode::kSgbm},
                    {"hh", perception::SgbmMode::kHh}}),
              Int("disparity_window", &k->disparity.window),
              Num("disparity_min_fraction", &k->disparity.min_fraction),
              Num("disparity_max_spread", &k->disparity.max_spread),
              Num("r1", &s->r1),
              Num("r2", &s->r2),
              Num("type_b_offset", &s->type_b_offset),
              Num("second_cut_stroke", &s->second_cut_stroke),
              Num("fruit_radius_offset", &k->fruit_radius_offset),
              Num("rgbd_depth_band", &k->rgbd_depth_band),
              OrAuto("pixel_scale", &c->pixel_scale, &c->pixel_scale_auto, "a number or auto"),
              Num("fruit_min_radius_px", &k->fruit_split.min_radius_px),
              Num("fruit_min_separation_px", &k->fruit_split.min_separation_px),
              Num("fruit_merge_saddle", &k->fruit_split.merge_saddle),
              Int("fruit_max_fruits", &k->fruit_split.max_fruits),
              Num("fruit_max_hue_deg", &k->fruit_split.max_hue_deg),
              Int("normals_contour_step_px", &k->normals.contour_step_px),
              Num("normals_min_angle_deg", &k->normals.min_angle_deg),
              Num("normals_max_angle_deg", &k->normals.max_angle_deg),
              Num("normals_min_whr", &k->normals.min_whr),
              Num("normals_line_height", &k->normals.line_height),
              Num("normals_alpha", &k->normals.alpha),
              Int("normals_min_normals", &k->normals.min_normals),
              Pick("stereo_calibration", &k->stereo_calibration,
                   {{"procedure", perception::StereoCalibrationSource::kProcedure},
                    {"nominal", perception::StereoCalibrationSource::kNominal}})},
             {"segmenter"});
  if (const YAML::Node g = n["segmenter"]) {
    perception::OnnxSegmenterConfig& o = k->segmenter;
    ReadFields(r, g, "picking.segmenter",
               {Pick("kind", &k->segmenter_kind,
                     {{"classical", perception::SegmenterKind::kClassical},
                      {"onnx", perception::SegmenterKind::kOnnx}}),
                Text("model", &o.net.model), Int("input_size", &o.net.input_size),
                Num("conf_thresh", &o.net.conf_thresh), Num("nms_thresh", &o.net.nms_thresh),
                Int("max_detections", &o.net.max_detections),
                Pick("resize", &o.net.resize,
                     {{"letterbox", perception::ResizeMode::kLetterbox},
                      {"stretch", perception::ResizeMode::kStretch}}),
                Num("mask_threshold", &o.mask_threshold), Int("threads", &o.net.threads)},
               {"classes"});
    ReadClassList(r, g, "picking.segmenter.classes", &o.net.classes);
  }
}

void ReadCluster(YamlReader& r, const YAML::Node& n, sim::ClusterConfig* k) {
  ReadFields(r, n, "cluster",
             {Vec("anchor", &k->anchor),
              Int("fruits_min", &k->fruits_min),
              Int("fruits_max", &k->fruits_max),
              Span("fruit_diameter", &k->fruit_diameter),
              Span("fruit_mass", &k->fruit_mass),
              Num("fruit_irregularity", &k->fruit_irregularity),
              Span("main_stem_length", &k->main_stem_length),
              Num("main_stem_diameter", &k->main_stem_diameter),
              Int("main_stem_segments", &k->main_stem_segments),
              Span("main_stem_tilt_deg", &k->main_stem_tilt_deg),
              Span("azimuth_deg", &k->azimuth_deg),
              Int("primary_stalks_min", &k->primary_stalks_min),
              Int("primary_stalks_max", &k->primary_stalks_max),
              Span("stalk_length", &k->stalk_length),
              Num("stalk_diameter", &k->stalk_diameter),
              Int("stalk_segments", &k->stalk_segments),
              Span("stalk_spread_deg", &k->stalk_spread_deg),
              Span("pedicel_length", &k->pedicel_length),
              Num("pedicel_diameter", &k->pedicel_diameter),
              Int("rachis_forks_min", &k->rachis_forks_min),
              Int("rachis_forks_max", &k->rachis_forks_max),
              Span("rachis_length", &k->rachis_length),
              Num("joint_stiffness", &k->joint_stiffness),
              Num("joint_damping", &k->joint_damping),
              Num("wood_density", &k->wood_density),
              Num("picking_offset", &k->picking_offset),
              Int("leaves_min", &k->leaves_min),
              Int("leaves_max", &k->leaves_max),
              Span("leaf_length", &k->leaf_length),
              Vec("fruit_color", &k->fruit_color),
              Num("half_mature_fraction", &k->half_mature_fraction),
              Vec("half_mature_color", &k->half_mature_color),
              Vec("stem_color", &k->stem_color),
              Vec("leaf_color", &k->leaf_color),
              Vec("branch_color", &k->branch_color),
              Num("color_variation", &k->color_variation)});
}

// orchard.anchors: a list of [x, y, z] points.
Field Anchors(const char* name, std::vector<Eigen::Vector3d>* out) {
  return {name, [name, out](YamlReader& r, const YAML::Node& m, const std::string& p) {
            const YAML::Node n = m[name];
            if (!n) return;
            const std::string key = YamlReader::Join(p, name);
            if (!n.IsSequence() || n.size() == 0) {
              r.Fail(key, YamlReader::LineOf(n), "expected a list of [x, y, z] points");
            }
            out->clear();
            for (std::size_t i = 0; i < n.size(); ++i) {
              const std::string item = key + "[" + std::to_string(i) + "]";
              if (!n[i].IsSequence() || n[i].size() != 3) {
                r.Fail(item, YamlReader::LineOf(n[i]), "expected a list of 3 numbers");
              }
              Eigen::Vector3d v;
              for (int a = 0; a < 3; ++a) v[a] = r.As<double>(n[i][a], item, "a list of 3 numbers");
              out->push_back(v);
            }
          }};
}

void ReadOrchard(YamlReader& r, const YAML::Node& n, sim::OrchardConfig* k) {
  k->enabled = true;
  ReadFields(
      r, n, "orchard",
      {Pick("tree", &k->tree,
            {{"sticks", sim::OrchardTree::kSticks}, {"grown", sim::OrchardTree::kGrown}}),
       Anchors("anchors", &k->anchors), Int("clusters", &k->clusters),
       Vec("crown_centre", &k->crown_centre), Num("crown_width", &k->crown_width),
       Num("crown_height", &k->crown_height), Num("crown_depth", &k->crown_depth),
       Num("trunk_diameter", &k->trunk_diameter), Int("compound_leaves", &k->compound_leaves),
       Int("leaflet_pairs_min", &k->leaflet_pairs_min),
       Int("leaflet_pairs_max", &k->leaflet_pairs_max), Span("leaflet_length", &k->leaflet_length),
       Num("front_leaf_fraction", &k->front_leaf_fraction),
       Int("background_trees", &k->background_trees), Vec("ground_color", &k->ground_color),
       Vec("sky_color", &k->sky_color), Vec("wood_color", &k->wood_color)});
}

void ReadPreposition(YamlReader& r, const YAML::Node& n, PrepositionConfig* k) {
  perception::BoxPairingConfig& p = k->pairing;
  ReadFields(r, n, "preposition",
             {Num("min_iou", &p.min_iou), Num("min_similarity", &p.min_similarity),
              Int("row_slack", &p.row_slack), Int("max_disparity", &p.max_disparity),
              Int("min_templates_px", &p.min_templates_px),
              Int("max_correction_px", &p.max_correction_px), Num("match_iou", &k->match_iou),
              Flag("rgbd", &k->rgbd), Span("rgbd_distances", &k->rgbd_distances)},
             {"detector"});
  if (const YAML::Node d = n["detector"]) {
    ReadDetector(r, d, "preposition.detector", &k->detector, false);
  }
}

void ReadFruitTrack(YamlReader& r, const YAML::Node& n, FruitTrackConfig* k) {
  ReadFields(r, n, "fruit_track",
             {Num("distance", &k->distance), Num("height", &k->height), Span("span", &k->span),
              Num("speed", &k->speed), Num("fps", &k->fps), Num("breeze", &k->breeze),
              Num("breeze_time", &k->breeze_time), Num("min_visibility", &k->min_visibility)},
             {"detector", "tracker", "score_thresholds"});
  if (const YAML::Node d = n["detector"]) {
    ReadDetector(r, d, "fruit_track.detector", &k->detector, true, {"half_mature"});
    if (const YAML::Node h = d["half_mature"]) {
      perception::ClassicalDetectorConfig& c = k->half_mature;
      ReadFields(
          r, h, "fruit_track.detector.half_mature",
          {Flag("enabled", &k->half_mature_enabled), Num("hue_min", &c.hue_min),
           Num("hue_max", &c.hue_max), Num("sat_min", &c.sat_min), Num("sat_max", &c.sat_max),
           Num("val_min", &c.val_min), Num("val_max", &c.val_max),
           Num("min_area_px", &c.min_area_px), Num("min_score", &c.min_score)});
    }
  }
  if (const YAML::Node t = n["tracker"]) {
    ReadTracker(r, t, "fruit_track.tracker", &k->tracker, {Num("min_box_area", &k->min_box_area)});
  }
  if (const YAML::Node l = n["score_thresholds"]) {
    const std::string key = "fruit_track.score_thresholds";
    if (!l.IsSequence() || l.size() == 0) {
      r.Fail(key, YamlReader::LineOf(l), "expected a list of scores in [0, 1]");
    }
    k->score_thresholds.clear();
    for (std::size_t i = 0; i < l.size(); ++i) {
      k->score_thresholds.push_back(
          r.As<double>(l[i], key + "[" + std::to_string(i) + "]", "a number"));
    }
  }
}

}  // namespace

void ReadLitchiScene(YamlReader& r, const YAML::Node& root, LitchiBenchConfig* c,
                     std::string* assets_dir) {
  r.ExpectMap(
      root, "",
      {"bench", "seed", "assets_dir", "physics", "cluster", "orchard", "settle", "stereo", "rgbd",
       "lighting", "render", "look", "background_color", "fruit_texture_variant",
       "background_texture_variant", "props", "picking", "preposition", "fruit_track", "dataset"});
  ReadSeed(r, root, &c->seed);
  r.String(root, "", "assets_dir", assets_dir);
  r.Vector3(root, "", "background_color", &c->rig.background_color);
  for (const Field& f : {Pick("look", &c->rig.look,
                              {{"real", sim::LitchiLook::kReal},
                               {"reference", sim::LitchiLook::kReference}}),
                         Variant("fruit_texture_variant", &c->rig.fruit_texture_variant),
                         Variant("background_texture_variant", &c->rig.background_texture_variant),
                         Props("props", &c->rig.props, true)}) {
    f.read(r, root, "");
  }
  if (const YAML::Node n = root["physics"]) {
    sim::PhysicsConfig& p = c->world.physics;
    ReadFields(r, n, "physics", {Num("rate_hz", &p.rate_hz), Num("gravity", &p.gravity)});
  }
  if (const YAML::Node n = root["cluster"]) ReadCluster(r, n, &c->world.cluster);
  if (const YAML::Node n = root["orchard"]) ReadOrchard(r, n, &c->orchard);
  if (const YAML::Node n = root["settle"]) {
    sim::SettleConfig& k = c->world.settle;
    ReadFields(
        r, n, "settle",
        {Num("max_time", &k.max_time), Num("kinetic_energy", &k.kinetic_energy),
         Num("hold_time", &k.hold_time), Num("wind_force", &k.wind_force),
         Num("wind_time", &k.wind_time), Num("wind_until", &k.wind_until),
         Num("damping", &k.damping), Int("solver_iterations", &k.solver_iterations),
         Int("coarse_iterations", &k.coarse_iterations), Num("refine_energy", &k.refine_energy),
         Int("breeze_iterations", &k.breeze_iterations)});
  }
  if (const YAML::Node n = root["stereo"]) {
    sim::StereoRigConfig& k = c->rig.stereo;
    std::vector<Field> fields = {Vec("position", &k.position),
                                 Int("width", &k.width),
                                 Int("height", &k.height),
                                 Num("fx", &k.fx),
                                 Num("fy", &k.fy),
                                 Num("baseline", &k.baseline),
                                 Num("error_rotation_deg", &k.error_rotation_deg),
                                 Num("error_translation", &k.error_translation)};
    for (Field& f : ColourCameraFields(&k.camera)) fields.push_back(std::move(f));
    ReadFields(r, n, "stereo", fields, {"calibration", "tolerances", "auto_exposure", "imager"});
    ReadColourCameraSections(r, n, "stereo", &k.camera);
    if (const YAML::Node b = n["calibration"]) {
      sim::CalibrationTargetConfig& t = k.calibration;
      ReadFields(r, b, "stereo.calibration",
                 {Int("inner_cols", &t.inner_cols), Int("inner_rows", &t.inner_rows),
                  Num("square_m", &t.square_m), Int("poses", &t.poses),
                  Num("distance_m", &t.distance_m), Num("max_tilt_deg", &t.max_tilt_deg),
                  Num("flatness_m", &t.flatness_m), Num("print_scale", &t.print_scale)});
    }
    if (const YAML::Node b = n["tolerances"]) {
      sim::StereoTolerancesConfig& t = k.tolerances;
      ReadFields(r, b, "stereo.tolerances",
                 {Num("focal", &t.focal), Num("principal_point_px", &t.principal_point_px),
                  Num("k1", &t.k1), Num("decentering", &t.decentering),
                  Num("rotation_deg", &t.rotation_deg), Num("translation_m", &t.translation_m)});
    }
  }
  if (const YAML::Node n = root["rgbd"]) {
    sim::LitchiRgbdConfig& k = c->rig.rgbd;
    std::vector<Field> fields = {Vec("position", &k.position), Int("width", &k.width),
                                 Int("height", &k.height), Num("hfov_deg", &k.hfov_deg)};
    for (Field& f : ColourCameraFields(&k.camera)) fields.push_back(std::move(f));
    ReadFields(r, n, "rgbd", fields, {"depth", "auto_exposure", "imager"});
    ReadColourCameraSections(r, n, "rgbd", &k.camera);
    if (const YAML::Node d = n["depth"]) ReadDepth(r, d, "rgbd.depth", &k.depth);
  }
  if (const YAML::Node n = root["lighting"]) ReadLighting(r, n, &c->rig.lighting);
  if (const YAML::Node n = root["render"]) ReadRender(r, n, &c->rig.gl_backend);
  if (const YAML::Node n = root["dataset"]) ReadDataset(r, n, &c->dataset);
  if (const YAML::Node n = root["picking"]) ReadPicking(r, n, c);
  if (const YAML::Node n = root["preposition"]) ReadPreposition(r, n, &c->preposition);
  if (const YAML::Node n = root["fruit_track"]) ReadFruitTrack(r, n, &c->fruit_track);
}

}  // namespace silbench::bench::scene_schema
