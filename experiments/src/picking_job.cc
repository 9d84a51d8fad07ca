#include "silbench/experiments/picking_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/experiments/output_dir.h"
#include "silbench/experiments/picking_draw.h"
#include "silbench/experiments/png_io.h"
#include "silbench/perception/picking/picking_point.h"
#include "silbench/perception/stereo/sgbm_matcher.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/physics/litchi_cluster.h"

namespace silbench::experiments {
namespace {

constexpr std::uint64_t kPickingStream = 0x7069636b;  // "pick"

perception::KmeansHarrisConfig MethodConfig(const sim::PickingSettings& p) {
  perception::KmeansHarrisConfig c;
  c.histogram_smoothing = p.histogram_smoothing;
  c.peak_separation = p.peak_separation;
  c.kmeans_iterations = p.kmeans_iterations;
  c.kmeans_epsilon = p.kmeans_epsilon;
  c.min_region_area = p.min_region_area;
  c.roi_width = p.roi_width;
  c.roi_height = p.roi_height;
  c.harris_block = p.harris_block;
  c.harris_aperture = p.harris_aperture;
  c.harris_k = p.harris_k;
  c.harris_quality = p.harris_quality;
  c.max_corners = p.max_corners;
  c.min_corner_distance = p.min_corner_distance;
  c.circle_radius = p.circle_radius;
  c.stem_threshold = p.stem_threshold;
  c.hough_rho = p.hough_rho;
  c.hough_theta_deg = p.hough_theta_deg;
  c.hough_threshold = p.hough_threshold;
  c.hough_min_length = p.hough_min_length;
  c.hough_max_gap = p.hough_max_gap;
  c.canny_low = p.canny_low;
  c.canny_high = p.canny_high;
  return c;
}

perception::SgbmConfig StereoConfig(const sim::PickingSettings& p) {
  perception::SgbmConfig c;
  c.min_disparity = p.sgbm_min_disparity;
  c.num_disparities = p.sgbm_num_disparities;
  c.block_size = p.sgbm_block_size;
  c.uniqueness_ratio = p.sgbm_uniqueness_ratio;
  c.p1 = p.sgbm_p1;
  c.p2 = p.sgbm_p2;
  c.disp12_max_diff = p.sgbm_disp12_max_diff;
  c.speckle_window = p.sgbm_speckle_window;
  c.speckle_range = p.sgbm_speckle_range;
  c.pre_filter_cap = p.sgbm_pre_filter_cap;
  c.mode = p.sgbm_mode;
  return c;
}

// The RGB-D path (paper 001): depth at the point (median of the valid window pixels), plus the
// fruit-radius offset when the point lies on the fruit region, back-projected.
bool RgbdPoint(const sim::RgbdFrame& f, const perception::PickingResult& r,
               const perception::ClusterSegmentation& seg, const sim::PickingSettings& p,
               Eigen::Vector3d* out) {
  const int cx = static_cast<int>(std::lround(r.point.x()));
  const int cy = static_cast<int>(std::lround(r.point.y()));
  std::vector<float> zs;
  for (int y = cy - p.disparity_window; y <= cy + p.disparity_window; ++y)
    for (int x = cx - p.disparity_window; x <= cx + p.disparity_window; ++x) {
      if (x < 0 || y < 0 || x >= f.depth.width || y >= f.depth.height) continue;
      if (f.depth.at(x, y) > 0.0f) zs.push_back(f.depth.at(x, y));
    }
  if (zs.empty()) return false;
  std::nth_element(zs.begin(), zs.begin() + static_cast<long>(zs.size() / 2), zs.end());
  double z = zs[zs.size() / 2];
  const bool on_fruit = seg.found && cx >= 0 && cy >= 0 && cx < seg.mask.width &&
                        cy < seg.mask.height && seg.mask.at(cx, cy) != 0;
  if (on_fruit) z += p.fruit_radius_offset;
  const CameraIntrinsics& k = f.camera.intrinsics;
  *out = f.camera.X_WC *
         Eigen::Vector3d((r.point.x() - k.cx) * z / k.fx, (r.point.y() - k.cy) * z / k.fy, z);
  return true;
}

std::string Csv(const std::vector<PickingRecord>& rows) {
  std::ostringstream o;
  o << "cluster,seed,fruits,settled,settle_time_s,type,deviation_deg,method,found,failure,pred_u,"
       "pred_v,true_u,true_v,err_px,stereo_matched,pred_x,pred_y,pred_z,true_x,true_y,true_z,"
       "err_m,within_r1,within_r2,rgbd_found,rgbd_err_m\n";
  char buf[1024];
  for (const PickingRecord& r : rows) {
    std::snprintf(buf, sizeof(buf),
                  "%d,%llu,%d,%d,%.3f,%c,%.2f,%s,%d,%s,%.2f,%.2f,%.2f,%.2f,%.2f,%d,%.5f,%.5f,%.5f,"
                  "%.5f,%.5f,%.5f,%.5f,%d,%d,%d,%.5f\n",
                  r.cluster, static_cast<unsigned long long>(r.seed), r.fruits, r.settled,
                  r.settle_time_s, r.type, r.deviation_deg, r.method.c_str(), r.found,
                  r.failure.empty() ? "" : ("\"" + r.failure + "\"").c_str(), r.pred_u, r.pred_v,
                  r.true_u, r.true_v, r.err_px, r.stereo_matched, r.pred_x, r.pred_y, r.pred_z,
                  r.true_x, r.true_y, r.true_z, r.err_m, r.within_r1, r.within_r2, r.rgbd_found,
                  r.rgbd_err_m);
    o << buf;
  }
  return o.str();
}

}  // namespace

std::string PickingSummaryJson(const sim::LitchiSceneConfig& config,
                               const std::vector<PickingRecord>& records) {
  nlohmann::ordered_json j;
  j["scene"] = config.source_file;
  j["seed"] = config.seed;
  j["r1_m"] = config.picking.r1;
  j["r2_m"] = config.picking.r2;
  std::map<std::string, std::vector<const PickingRecord*>> by_method;
  std::vector<std::string> order;
  int clusters = 0, settled = 0, type_b = 0;
  for (const PickingRecord& r : records) {
    if (!by_method.count(r.method)) order.push_back(r.method);
    by_method[r.method].push_back(&r);
  }
  if (!order.empty()) {
    for (const PickingRecord* r : by_method[order.front()]) {
      ++clusters;
      settled += r->settled;
      type_b += r->type == 'B';
    }
  }
  j["clusters"] = clusters;
  j["settled"] = clusters ? static_cast<double>(settled) / clusters : 0.0;
  j["type_b_fraction"] = clusters ? static_cast<double>(type_b) / clusters : 0.0;
  nlohmann::ordered_json methods = nlohmann::ordered_json::object();
  for (const std::string& m : order) {
    const auto& rs = by_method[m];
    int found = 0, matched = 0, in1 = 0, in2 = 0, rgbd = 0;
    double px_sum = 0, px_max = 0, m_sum = 0, m_max = 0, rgbd_sum = 0;
    for (const PickingRecord* r : rs) {
      if (r->found) {
        ++found;
        px_sum += r->err_px;
        px_max = std::max(px_max, r->err_px);
      }
      if (r->stereo_matched) {
        ++matched;
        m_sum += r->err_m;
        m_max = std::max(m_max, r->err_m);
      }
      in1 += r->within_r1;
      in2 += r->within_r2;
      if (r->rgbd_found) {
        ++rgbd;
        rgbd_sum += r->rgbd_err_m;
      }
    }
    const double n = std::max<std::size_t>(1, rs.size());
    methods[m] = {{"found_rate", found / n},
                  {"stereo_matched_rate", matched / n},
                  {"success_r1", in1 / n},
                  {"success_r2", in2 / n},
                  {"err_px_mean", found ? px_sum / found : 0.0},
                  {"err_px_max", px_max},
                  {"err_m_mean", matched ? m_sum / matched : 0.0},
                  {"err_m_max", m_max},
                  {"rgbd_found_rate", rgbd / n},
                  {"rgbd_err_m_mean", rgbd ? rgbd_sum / rgbd : 0.0}};
  }
  j["methods"] = methods;
  return j.dump(2) + "\n";
}

std::vector<PickingRecord> RunPickingJob(const sim::LitchiSceneConfig& config,
                                         const PickingJobOptions& o, std::ostream& log) {
  if (o.clusters < 1 || o.clusters > 100000) {
    throw InputError("--clusters", "--clusters", 0,
                     "must be in [1, 100000], got " + std::to_string(o.clusters));
  }
  std::vector<std::string> methods;
  if (o.method == "both") {
    methods = {"kmeans_harris", "midline"};
  } else if (o.method == "kmeans_harris" || o.method == "midline") {
    methods = {o.method};
  } else {
    throw InputError("--method", "--method", 0,
                     "must be kmeans_harris, midline or both, got '" + o.method + "'");
  }
  std::unique_ptr<StagedOutputDir> out;
  if (!o.out_dir.empty()) out = std::make_unique<StagedOutputDir>(o.out_dir);
  if (out && o.images) std::filesystem::create_directories(out->Path("images"));

  const sim::PickingSettings& ps = config.picking;
  const perception::KmeansHarrisConfig method_config = MethodConfig(ps);
  const perception::KmeansHarrisPicker kmeans(method_config);
  const perception::MidlinePicker midline(method_config, ps.midline_height);
  const perception::SgbmMatcher matcher(StereoConfig(ps));
  sim::LitchiRig rig(config);
  std::vector<PickingRecord> rows;
  const auto wall0 = std::chrono::steady_clock::now();
  for (int c = 0; c < o.clusters; ++c) {
    sim::LitchiSceneConfig cc = config;
    cc.seed = StreamSeed(config.seed, kPickingStream, static_cast<std::uint64_t>(c));
    const sim::ClusterSpec spec = sim::GenerateCluster(cc.cluster, cc.seed);
    sim::ClusterWorld world(cc, spec);
    const sim::SettleResult settle = world.Settle();
    const sim::ClusterSnapshot pose = world.Snapshot();
    const sim::ClusterTruth truth = world.Truth();
    const sim::StereoFrame stereo = rig.RenderStereo(spec, pose, truth, cc.seed);
    const sim::RgbdFrame rgbd = rig.RenderRgbd(spec, pose, truth, cc.seed);
    const sim::ClusterViewTruth& gt = stereo.left_truth;

    PickingRecord base;
    base.cluster = c;
    base.seed = cc.seed;
    base.fruits = static_cast<int>(spec.fruits.size());
    base.settled = settle.settled;
    base.settle_time_s = SimTimeToSeconds(settle.time);
    base.true_u = gt.picking_px.x();
    base.true_v = gt.picking_px.y();
    base.true_x = truth.picking_point_W.x();
    base.true_y = truth.picking_point_W.y();
    base.true_z = truth.picking_point_W.z();
    base.type = gt.type;
    base.deviation_deg = gt.deviation_deg;

    perception::PickingResult kh_left, mid_left;
    for (const std::string& m : methods) {
      PickingRecord r = base;
      r.method = m;
      const perception::PickingResult res =
          m == "midline" ? midline.Find(stereo.left) : kmeans.Find(stereo.left);
      (m == "midline" ? mid_left : kh_left) = res;
      r.found = res.found;
      r.failure = res.failure;
      const bool in_image = res.found && res.point.x() >= 0 && res.point.y() >= 0 &&
                            res.point.x() < stereo.left.width && res.point.y() < stereo.left.height;
      if (res.found) {
        r.pred_u = res.point.x();
        r.pred_v = res.point.y();
        r.err_px = (res.point - gt.picking_px).norm();
      }
      if (in_image) {
        // Stereo: SGBM around the point, the disparity there, triangulation.
        const int win = 48;
        const perception::DisparityMap map = matcher.Match(
            stereo.left, stereo.right, static_cast<int>(res.point.x()) - win,
            static_cast<int>(res.point.y()) - win, static_cast<int>(res.point.x()) + win,
            static_cast<int>(res.point.y()) + win);
        const perception::DisparitySample d =
            perception::DisparityAt(map, res.point, ps.disparity_window, ps.disparity_min_fraction,
                                    ps.disparity_max_spread);
        if (d.valid) {
          const Eigen::Vector3d p =
              perception::Triangulate(stereo.left_camera, stereo.baseline, res.point, d.disparity);
          r.stereo_matched = true;
          r.pred_x = p.x();
          r.pred_y = p.y();
          r.pred_z = p.z();
          r.err_m = (p - truth.picking_point_W).norm();
          r.within_r1 = r.err_m <= ps.r1;
          r.within_r2 = r.err_m <= ps.r2;
        }
      }
      // The RGB-D path on the RGB-D camera's own image.
      const perception::PickingResult rr =
          m == "midline" ? midline.Find(rgbd.rgb) : kmeans.Find(rgbd.rgb);
      if (rr.found) {
        const perception::ClusterSegmentation seg =
            perception::SegmentCluster(rgbd.rgb, method_config);
        Eigen::Vector3d p;
        if (RgbdPoint(rgbd, rr, seg, ps, &p)) {
          r.rgbd_found = true;
          r.rgbd_err_m = (p - truth.picking_point_W).norm();
        }
      }
      rows.push_back(r);
    }
    if (out && o.images) {
      char name[64];
      std::snprintf(name, sizeof(name), "images/cluster_%03d.png", c);
      WritePngRgb8(out->Path(name), DrawPicking(stereo.left, kh_left, mid_left, gt));
    }
    if (o.progress) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      std::fprintf(stderr, "\rpicking: %d/%d clusters, %.2f clusters/s   ", c + 1, o.clusters,
                   (c + 1) / std::max(wall, 1e-9));
      std::fflush(stderr);
    }
  }
  if (o.progress) std::fprintf(stderr, "\n");
  if (out) {
    out->WriteText("clusters.csv", Csv(rows));
    out->WriteText("summary.json", PickingSummaryJson(config, rows));
    out->Commit();
    log << "wrote " << o.out_dir << "/clusters.csv, summary.json" << (o.images ? ", images/" : "")
        << "\n";
  }
  return rows;
}

}  // namespace silbench::experiments
