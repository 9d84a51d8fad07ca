#include "silbench/experiments/jobs/preposition_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "silbench/bench/loop/litchi_scoring.h"
#include "silbench/bench/loop/stereo_rig_calibration.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/core/sensor_frame.h"
#include "silbench/core/statistics.h"
#include "silbench/experiments/build_info.h"
#include "silbench/experiments/formats/litchi_formats.h"
#include "silbench/experiments/report/picking_draw.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/io/progress_line.h"
#include "silbench/perception/detector.h"
#include "silbench/perception/onnx_segmenter.h"
#include "silbench/perception/picking/fruit_instances.h"
#include "silbench/perception/picking/picking_point.h"
#include "silbench/perception/stereo/box_pairing.h"
#include "silbench/perception/stereo/stereo_calibration.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/litchi_stage.h"
#include "silbench/sim/orchard.h"
#include "silbench/sim/render/renderer.h"

namespace silbench::experiments {
namespace {

constexpr std::uint64_t kPrepositionStream = 0x70726570;  // "prep"

// One view: the tree, its settled clusters and the stereo frame.
struct TreeShot {
  std::unique_ptr<sim::LitchiStage> stage;  // the tree and its settled clusters
  sim::StereoFrame stereo;
  sim::RgbdFrame rgbd;  // with preposition.rgbd
};

TreeShot ShootTree(const bench::LitchiBenchConfig& config, std::uint64_t seed, sim::LitchiRig* rig,
                   bool rgbd) {
  TreeShot s;
  s.stage = std::make_unique<sim::LitchiStage>(config.world, config.orchard, seed);
  s.stage->Settle();
  s.stereo = rig->RenderStereo(s.stage->Scene(), seed);
  if (rgbd) s.rgbd = rig->RenderRgbd(s.stage->Scene(), seed);
  return s;
}

// View v of n: the RGB-D camera's distance in front of the crown's middle.
double RgbdDistance(const bench::PrepositionConfig& p, int v, int n) {
  return p.rgbd_distances.min + (p.rgbd_distances.max - p.rgbd_distances.min) * (v + 0.5) / n;
}

// The fruits of an RGB-D view: a segmenter's instance masks (picking.segmenter: onnx), or the red
// regions (the cluster detector's colour range) split into fruits.
std::vector<perception::FruitInstance> TreeFruits(const bench::LitchiBenchConfig& config,
                                                  const ImageRgb8& rgb, double distance,
                                                  const perception::OnnxSegmenter* segmenter) {
  std::vector<perception::FruitInstance> fruits;
  if (segmenter) {
    for (perception::SegmentedInstance& s : segmenter->Segment(rgb))
      fruits.push_back(std::move(s.mask));
    return fruits;
  }
  const Image<std::uint8_t> regions =
      perception::ColourFruitRegions(rgb, config.preposition.detector.classical);
  const perception::FruitSplitConfig split =
      config.picking.fruit_split.Scaled(bench::FruitSplitReferenceDistance() / distance);
  return perception::RedFruits(rgb, regions, split);
}

// The RGB-D fruit localisation on a tree: each fruit located from its own depth, scored against
// every cluster's true fruits.
int LocateTreeFruits(const bench::LitchiBenchConfig& config, const TreeShot& shot, double distance,
                     int view, const perception::OnnxSegmenter* segmenter,
                     std::vector<bench::FruitRecord>* out) {
  const sim::RgbdFrame& f = shot.rgbd;
  std::vector<bench::TrueFruit> truth;
  for (std::size_t c = 0; c < shot.stage->truths().size(); ++c) {
    for (std::size_t t = 0; t < shot.stage->truths()[c].fruit_centres.size(); ++t) {
      truth.push_back({static_cast<int>(c), static_cast<int>(t),
                       shot.stage->truths()[c].fruit_centres[t],
                       f.clusters[c].fruits[t].visible_fraction});
    }
  }
  const std::size_t first = out->size();
  const int false_fruits =
      bench::ScoreFruitInstances(f, TreeFruits(config, f.rgb, distance, segmenter), truth,
                                 config.picking.fruit_radius_offset, out);
  for (std::size_t i = first; i < out->size(); ++i) (*out)[i].view = view;
  return false_fruits;
}

// The centroid of each cluster's visible fruit surface (the left camera's true depth), world
// frame, and its fruit pixel count; (0, 0) for a cluster not seen.
std::vector<std::pair<Eigen::Vector3d, int>> VisibleCentroids(const sim::StereoFrame& f) {
  const sim::ClusterViewTruth& view = f.left_truth;
  const CameraIntrinsics& k = f.left_camera.intrinsics;
  std::vector<std::pair<Eigen::Vector3d, int>> out(f.left_clusters.size(),
                                                   {Eigen::Vector3d::Zero(), 0});
  std::vector<int> owner(sim::kStemInstanceId, -1);  // fruit id -> cluster
  for (std::size_t c = 0; c < f.left_clusters.size(); ++c) {
    const sim::ClusterViewTruth& t = f.left_clusters[c];
    for (std::size_t i = 0; i < t.fruits.size(); ++i)
      owner[static_cast<std::size_t>(t.first_fruit_id) + i] = static_cast<int>(c);
  }
  for (int y = 0; y < k.height; ++y) {
    for (int x = 0; x < k.width; ++x) {
      const std::uint16_t id = view.ids.at(x, y);
      const float z = view.depth.at(x, y);
      if (id == 0 || id >= sim::kStemInstanceId || owner[id] < 0 || !(z > 0.0f)) continue;
      auto& [sum, count] = out[static_cast<std::size_t>(owner[id])];
      sum += Eigen::Vector3d((x - k.cx) * z / k.fx, (y - k.cy) * z / k.fy, z);
      ++count;
    }
  }
  for (auto& [p, count] : out) {
    if (count > 0) p = f.left_camera.X_WC * (p / count);
  }
  return out;
}

// The true cluster whose fruits cover most of `box` in an id image (-1: none's).
int MajorityCluster(const perception::Box& box, const IdImage& ids,
                    const std::vector<sim::ClusterViewTruth>& clusters) {
  std::vector<int> votes(clusters.size(), 0);
  const int x0 = std::max(0, static_cast<int>(box.x0)), y0 = std::max(0, static_cast<int>(box.y0));
  const int x1 = std::min(ids.width, static_cast<int>(std::ceil(box.x1)));
  const int y1 = std::min(ids.height, static_cast<int>(std::ceil(box.y1)));
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const int id = ids.at(x, y);
      for (std::size_t c = 0; c < clusters.size(); ++c) {
        const int i = id - clusters[c].first_fruit_id;
        if (i >= 0 && i < static_cast<int>(clusters[c].fruits.size())) ++votes[c];
      }
    }
  }
  const auto best = std::max_element(votes.begin(), votes.end());
  return best == votes.end() || *best == 0 ? -1 : static_cast<int>(best - votes.begin());
}

perception::Box TruthBox(const sim::ClusterViewTruth& t,
                         const perception::StereoRectifier* rectifier) {
  perception::Box b{t.box_px[0], t.box_px[1], t.box_px[2], t.box_px[3]};
  if (!rectifier) return b;
  // The detections are on the rectified left image: the true box goes there too.
  const Eigen::Vector2d a = rectifier->ToRectified({b.x0, b.y0});
  const Eigen::Vector2d c = rectifier->ToRectified({b.x1, b.y1});
  return {a.x(), a.y(), c.x(), c.y()};
}

std::vector<perception::Box> Boxes(const perception::Detector& detector, const ImageRgb8& rgb,
                                   const CameraModel& camera) {
  SensorFrame frame;
  frame.rgb = rgb;
  frame.camera = camera;
  std::vector<perception::Box> out;
  for (const perception::Detection& d : detector.Detect(frame)) out.push_back(d.box);
  return out;
}

// The view's records: each true cluster seen in the left image (matched to a left box by IoU,
// greedily), then the pairs whose left box is no true cluster's.
std::vector<PrepositionRecord> ScoreView(const bench::LitchiBenchConfig& config, int view,
                                         const TreeShot& shot,
                                         const std::vector<perception::Box>& left_boxes,
                                         const perception::PairingResult& pairing,
                                         const perception::StereoRectifier* rectifier) {
  const sim::StereoFrame& f = shot.stereo;
  const auto centroids = VisibleCentroids(f);
  const std::size_t n = f.left_clusters.size();
  std::vector<int> box_cluster(left_boxes.size(), -1), cluster_box(n, -1);
  std::vector<std::tuple<double, int, int>> candidates;  // (IoU, box, cluster)
  for (std::size_t b = 0; b < left_boxes.size(); ++b) {
    for (std::size_t c = 0; c < n; ++c) {
      if (!f.left_clusters[c].cluster_visible) continue;
      const double iou = perception::IoU(left_boxes[b], TruthBox(f.left_clusters[c], rectifier));
      if (iou >= config.preposition.match_iou)
        candidates.emplace_back(iou, static_cast<int>(b), static_cast<int>(c));
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  for (const auto& [iou, b, c] : candidates) {
    if (box_cluster[static_cast<std::size_t>(b)] >= 0 ||
        cluster_box[static_cast<std::size_t>(c)] >= 0)
      continue;
    box_cluster[static_cast<std::size_t>(b)] = c;
    cluster_box[static_cast<std::size_t>(c)] = b;
  }
  std::vector<const perception::BoxPair*> pair_of(left_boxes.size(), nullptr);
  for (const perception::BoxPair& p : pairing.pairs) pair_of[static_cast<std::size_t>(p.left)] = &p;

  const Eigen::Isometry3d X_WC = f.left_camera.X_WC;
  const CameraIntrinsics& k = f.left_camera.intrinsics;
  auto measure = [&](const perception::BoxPair& p, PrepositionRecord* r) {
    r->paired = true;
    r->disparity = p.disparity;
    Eigen::Vector3d pc;
    if (rectifier) {
      pc = rectifier->TriangulateLeft({p.left_cx(), p.left_cy()}, p.disparity);
    } else {
      const double z = k.fx * f.baseline / p.disparity;
      pc = Eigen::Vector3d((p.left_cx() - k.cx) * z / k.fx, (p.left_cy() - k.cy) * z / k.fy, z);
    }
    const Eigen::Vector3d pw = X_WC * pc;
    r->pred_x = pw.x();
    r->pred_y = pw.y();
    r->pred_z = pw.z();
    r->measured_distance_m = pc.norm();
    r->mismatched =
        MajorityCluster(p.right_region, f.right_truth.ids, f.right_clusters) != r->cluster;
  };
  std::vector<PrepositionRecord> rows;
  for (std::size_t c = 0; c < n; ++c) {
    const sim::ClusterViewTruth& lt = f.left_clusters[c];
    if (!lt.cluster_visible) continue;
    PrepositionRecord r;
    r.view = view;
    r.cluster = static_cast<int>(c);
    r.fruits = static_cast<int>(lt.fruits.size());
    r.settled = shot.stage->settle()[c].settled;
    r.in_left = true;
    r.in_right = f.right_clusters[c].cluster_visible;
    double visible = 0.0, area = 0.0;
    for (const sim::FruitView& v : lt.fruits) {
      visible += v.visible_pixels;
      area += v.projected_area_px;
    }
    r.visible_fraction = area > 0.0 ? std::min(1.0, visible / area) : 0.0;
    const Eigen::Vector3d truth = centroids[c].first;
    r.true_x = truth.x();
    r.true_y = truth.y();
    r.true_z = truth.z();
    r.true_distance_m = (truth - X_WC.translation()).norm();
    const int b = cluster_box[c];
    r.detected = b >= 0;
    for (const perception::PairingRejection& j : pairing.rejected)
      if (j.left == b) r.not_paired = j.why;
    if (b >= 0 && pair_of[static_cast<std::size_t>(b)]) {
      measure(*pair_of[static_cast<std::size_t>(b)], &r);
      r.abs_err_m = std::abs(r.measured_distance_m - r.true_distance_m);
      r.rel_err = r.abs_err_m / r.true_distance_m;
      r.err_3d_m = (Eigen::Vector3d(r.pred_x, r.pred_y, r.pred_z) - truth).norm();
    }
    rows.push_back(r);
  }
  for (const perception::BoxPair& p : pairing.pairs) {
    if (box_cluster[static_cast<std::size_t>(p.left)] >= 0) continue;
    PrepositionRecord r;
    r.view = view;
    r.on_cluster = MajorityCluster(left_boxes[static_cast<std::size_t>(p.left)], f.left_truth.ids,
                                   f.left_clusters);
    measure(p, &r);
    rows.push_back(r);
  }
  return rows;
}

std::string Csv(const std::vector<PrepositionRecord>& rows) {
  std::ostringstream o;
  o.precision(6);
  o << "view,cluster,fruits,settled,in_left,in_right,visible_fraction,detected,paired,mismatched,"
       "disparity_px,pred_x,pred_y,pred_z,true_x,true_y,true_z,true_distance_m,"
       "measured_distance_m,abs_err_m,rel_err,err_3d_m,on_cluster,not_paired\n";
  for (const PrepositionRecord& r : rows) {
    o << r.view << ',' << r.cluster << ',' << r.fruits << ',' << r.settled << ',' << r.in_left
      << ',' << r.in_right << ',' << r.visible_fraction << ',' << r.detected << ',' << r.paired
      << ',' << r.mismatched << ',' << r.disparity << ',' << r.pred_x << ',' << r.pred_y << ','
      << r.pred_z << ',' << r.true_x << ',' << r.true_y << ',' << r.true_z << ','
      << r.true_distance_m << ',' << r.measured_distance_m << ',' << r.abs_err_m << ',' << r.rel_err
      << ',' << r.err_3d_m << ',' << r.on_cluster << ",\"" << r.not_paired << "\"\n";
  }
  return o.str();
}

bool Scored(const PrepositionRecord& r) { return r.cluster >= 0 && r.paired && !r.mismatched; }

// The paper's Table 3: each correctly paired cluster's laser (true) and vision (measured)
// distance and the errors, then the max, mean and std of the absolute error and the mean relative
// error.
std::string Table3(const std::vector<PrepositionRecord>& rows,
                   const std::vector<std::pair<std::string, double>>& metrics) {
  std::ostringstream o;
  char line[256];
  o << "# Pre-positioning: vision measurements and their errors (layout of the paper's Table 3)\n\n"
    << "| view | cluster | true distance / mm | measured distance / mm | absolute error / mm | "
       "relative error / % |\n|---:|---:|---:|---:|---:|---:|\n";
  for (const PrepositionRecord& r : rows) {
    if (!Scored(r)) continue;
    std::snprintf(line, sizeof(line), "| %d | %d | %.1f | %.1f | %.1f | %.2f |\n", r.view,
                  r.cluster, 1e3 * r.true_distance_m, 1e3 * r.measured_distance_m,
                  1e3 * r.abs_err_m, 100.0 * r.rel_err);
    o << line;
  }
  auto get = [&](const char* key) {
    for (const auto& [k, v] : metrics)
      if (k == key) return v;
    return 0.0;
  };
  std::snprintf(line, sizeof(line),
                "\n| | max | mean | std |\n|---|---:|---:|---:|\n| absolute error / mm | %.1f | "
                "%.1f | %.1f |\n",
                1e3 * get("abs_err_m_max"), 1e3 * get("abs_err_m_mean"),
                1e3 * get("abs_err_m_std"));
  o << line;
  std::snprintf(line, sizeof(line), "| relative error / %% | %.2f | %.2f | |\n",
                100.0 * get("rel_err_max"), 100.0 * get("rel_err_mean"));
  o << line;
  std::snprintf(line, sizeof(line),
                "\n%d clusters in the left view, %.0f %% detected, %.0f %% of those in both views "
                "paired; %d mismatched pairs, %d pairs of a cluster's fragments, %d false "
                "pairs.\n",
                static_cast<int>(get("clusters")), 100.0 * get("detected_rate"),
                100.0 * get("paired_rate"), static_cast<int>(get("mismatched_pairs")),
                static_cast<int>(get("fragment_pairs")), static_cast<int>(get("false_pairs")));
  o << line;
  return o.str();
}

ImageRgb8 DrawView(const TreeShot& shot, const ImageRgb8& left,
                   const std::vector<perception::Box>& boxes,
                   const perception::PairingResult& pairing,
                   const std::vector<PrepositionRecord>& rows) {
  std::vector<PrepositionView> marks;
  for (const perception::Box& b : boxes) marks.push_back({b, false, 0.0, -1.0});
  for (const perception::BoxPair& p : pairing.pairs) {
    PrepositionView& m = marks[static_cast<std::size_t>(p.left)];
    m.paired = true;
    for (const PrepositionRecord& r : rows) {
      if (r.paired && std::abs(r.disparity - p.disparity) < 1e-12) {
        m.measured_m = r.measured_distance_m;
        m.true_m = r.cluster >= 0 ? r.true_distance_m : -1.0;
      }
    }
  }
  std::vector<perception::Box> truth;
  for (const sim::ClusterViewTruth& t : shot.stereo.left_clusters) {
    if (t.cluster_visible) truth.push_back({t.box_px[0], t.box_px[1], t.box_px[2], t.box_px[3]});
  }
  return DrawPreposition(left, marks, truth);
}

}  // namespace

std::vector<std::pair<std::string, double>> PrepositionMetrics(
    const std::vector<PrepositionRecord>& records) {
  int clusters = 0, detected = 0, both = 0, paired = 0, mismatched = 0, false_pairs = 0,
      fragment_pairs = 0;
  std::vector<double> abs_err, rel_err, err_3d;
  for (const PrepositionRecord& r : records) {
    if (r.cluster < 0) {
      ++(r.on_cluster >= 0 ? fragment_pairs : false_pairs);
      continue;
    }
    ++clusters;
    detected += r.detected;
    if (r.in_right) {
      ++both;
      paired += r.paired;
    }
    if (r.paired && r.mismatched) ++mismatched;
    if (Scored(r)) {
      abs_err.push_back(r.abs_err_m);
      rel_err.push_back(r.rel_err);
      err_3d.push_back(r.err_3d_m);
    }
  }
  return {{"clusters", clusters},
          {"detected_rate", clusters ? static_cast<double>(detected) / clusters : 0.0},
          {"paired_rate", both ? static_cast<double>(paired) / both : 0.0},
          {"mismatched_pairs", mismatched},
          {"fragment_pairs", fragment_pairs},
          {"false_pairs", false_pairs},
          {"scored", static_cast<double>(abs_err.size())},
          {"abs_err_m_max", Max(abs_err)},
          {"abs_err_m_mean", Mean(abs_err)},
          {"abs_err_m_std", Std(abs_err)},
          {"abs_err_m_median", Quantile(abs_err, 0.5)},
          {"abs_err_m_p90", Quantile(abs_err, 0.9)},
          {"rel_err_mean", Mean(rel_err)},
          {"rel_err_max", Max(rel_err)},
          {"err_3d_m_mean", Mean(err_3d)},
          {"err_3d_m_p90", Quantile(err_3d, 0.9)}};
}

std::string PrepositionSummaryJson(const bench::LitchiBenchConfig& config,
                                   const std::vector<PrepositionRecord>& records,
                                   const bench::FruitLocalisation* fruits) {
  nlohmann::ordered_json j;
  j["scene"] = config.source_file;
  j["seed"] = config.seed;
  j["silbench"] = SilbenchVersion();
  j["git_commit"] = BuildGitCommit();
  j["detector"] = perception::DetectorLabel(config.preposition.detector);
  j["calibration"] = perception::StereoCalibrationSourceName(config.picking.stereo_calibration);
  int views = 0;
  for (const PrepositionRecord& r : records) views = std::max(views, r.view + 1);
  j["views"] = views;
  for (const auto& [k, v] : PrepositionMetrics(records)) j["preposition"][k] = v;
  if (fruits) {
    j["fruit_localisation"] = nlohmann::ordered_json::parse(FruitLocalisationJson(*fruits));
    j["fruit_localisation"]["rgbd_distances_m"] = {config.preposition.rgbd_distances.min,
                                                   config.preposition.rgbd_distances.max};
    // (the classical split, the reference, says nothing, as before there was a choice)
    if (config.picking.segmenter_kind == perception::SegmenterKind::kOnnx) {
      j["fruit_localisation"]["segmenter"] =
          perception::OnnxDetectorLabel(config.picking.segmenter.net.model);
    }
  }
  return j.dump(2) + "\n";
}

std::vector<PrepositionRecord> RunPrepositionJob(const bench::LitchiBenchConfig& config,
                                                 const PrepositionJobOptions& o, std::ostream& log,
                                                 bench::FruitLocalisation* fruits_out) {
  if (o.views < 1 || o.views > 10000) {
    throw InputError("--views", "--views", 0,
                     "must be in [1, 10000], got " + std::to_string(o.views));
  }
  if (!config.orchard.enabled) {
    throw InputError(config.source_file, "orchard", 0,
                     "the pre-positioning needs an orchard: section (a tree of clusters at "
                     "2.5-3 m), as in scenes/litchi_orchard.yaml");
  }
  std::unique_ptr<io::StagedOutputDir> out;
  if (!o.out_dir.empty()) out = std::make_unique<io::StagedOutputDir>(o.out_dir);
  if (out && o.images) std::filesystem::create_directories(out->Path("images"));
  // One pair of renderers; each view builds its rig on them (the RGB-D camera moves per view).
  const sim::RenderSize stereo_size = sim::LitchiStereoRenderSize(config.rig),
                        rgbd_size = sim::LitchiRgbdRenderSize(config.rig);
  sim::render::Renderer stereo_renderer(stereo_size.width, stereo_size.height,
                                        config.rig.gl_backend);
  sim::render::Renderer rgbd_renderer(rgbd_size.width, rgbd_size.height, config.rig.gl_backend);
  std::unique_ptr<perception::StereoRectifier> rectifier;
  if (config.picking.stereo_calibration == perception::StereoCalibrationSource::kProcedure) {
    sim::LitchiRig rig(config.rig, config.seed, &stereo_renderer, &rgbd_renderer);
    rectifier =
        std::make_unique<perception::StereoRectifier>(bench::CalibrateStereoRig(config, &rig));
    const perception::StereoCalibration& k = rectifier->calibration();
    log << "stereo calibration by procedure: board found in " << k.views_used << "/" << k.views
        << " view pairs, RMS " << k.rms_px << " px, baseline " << k.baseline_m() << " m\n";
  }
  const std::unique_ptr<perception::Detector> detector =
      perception::MakeDetector(config.preposition.detector);
  const std::unique_ptr<const perception::OnnxSegmenter> segmenter =
      config.picking.segmenter_kind == perception::SegmenterKind::kOnnx
          ? std::make_unique<perception::OnnxSegmenter>(config.picking.segmenter)
          : nullptr;
  std::vector<PrepositionRecord> rows;
  bench::FruitLocalisation fruits;
  io::ProgressLine progress(o.progress);
  for (int v = 0; v < o.views; ++v) {
    const std::uint64_t seed = StreamSeed(config.seed, kPrepositionStream, v);
    sim::LitchiRigConfig rig_config = config.rig;
    const double distance = RgbdDistance(config.preposition, v, o.views);
    rig_config.rgbd.position.y() = config.orchard.crown_centre.y() - distance;
    sim::LitchiRig rig(rig_config, config.seed, &stereo_renderer, &rgbd_renderer);
    const TreeShot shot = ShootTree(config, seed, &rig, config.preposition.rgbd);
    if (config.preposition.rgbd) {
      fruits.false_fruits +=
          LocateTreeFruits(config, shot, distance, v, segmenter.get(), &fruits.fruits);
      fruits.clusters += static_cast<int>(shot.stage->truths().size());
    }
    std::pair<ImageRgb8, ImageRgb8> rect;
    if (rectifier) rect = rectifier->Rectify(shot.stereo.left, shot.stereo.right);
    const ImageRgb8& left = rectifier ? rect.first : shot.stereo.left;
    const ImageRgb8& right = rectifier ? rect.second : shot.stereo.right;
    const std::vector<perception::Box> lb = Boxes(*detector, left, shot.stereo.left_camera);
    const std::vector<perception::Box> rb = Boxes(*detector, right, shot.stereo.right_camera);
    const perception::PairingResult pairing =
        perception::PairBoxes(left, right, lb, rb, config.preposition.pairing);
    std::vector<PrepositionRecord> view_rows =
        ScoreView(config, v, shot, lb, pairing, rectifier.get());
    if (out && o.images) {
      char name[64];
      std::snprintf(name, sizeof(name), "images/view_%03d.png", v);
      io::WritePngRgb8(out->Path(name), DrawView(shot, left, lb, pairing, view_rows));
    }
    rows.insert(rows.end(), view_rows.begin(), view_rows.end());
    progress.Print("preposition: %d/%d views, %.1f s/view", v + 1, o.views,
                   progress.elapsed_s() / (v + 1));
  }
  progress.End();
  const bench::FruitLocalisation* located = config.preposition.rgbd ? &fruits : nullptr;
  if (out) {
    out->WriteText("clusters.csv", Csv(rows));
    if (located) out->WriteText("fruits.csv", FruitCsv(fruits.fruits));
    out->WriteText("summary.json", PrepositionSummaryJson(config, rows, located));
    out->WriteText("table3.md", Table3(rows, PrepositionMetrics(rows)));
    out->Commit();
    log << "wrote " << o.out_dir << "/clusters.csv, " << (located ? "fruits.csv, " : "")
        << "summary.json, table3.md" << (o.images ? ", images/" : "") << "\n";
  }
  if (fruits_out) *fruits_out = std::move(fruits);
  return rows;
}

}  // namespace silbench::experiments
