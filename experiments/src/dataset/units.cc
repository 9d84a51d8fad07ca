// One dataset unit, in a worker: its scene simulated and rendered, each render's images, masks,
// depth, labels and metadata written, and (tube bench) its MOTChallenge sequence.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "dataset/dataset_internal.h"
#include "silbench/bench/loop/picking_truth.h"
#include "silbench/core/random.h"
#include "silbench/core/sim_time.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/litchi_stage.h"
#include "silbench/sim/orchard.h"
#include "silbench/sim/tube_bench_rig.h"

namespace silbench::experiments::dataset_detail {
namespace {

std::string YoloLine(const Label& l, int w, int h) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%d %.6f %.6f %.6f %.6f\n", l.object.class_id,
                0.5 * (l.x0 + l.x1) / w, 0.5 * (l.y0 + l.y1) / h,
                static_cast<double>(l.x1 - l.x0) / w, static_cast<double>(l.y1 - l.y0) / h);
  return buf;
}

json CameraJson(const CameraModel& cam) {
  const CameraIntrinsics& k = cam.intrinsics;
  json X = json::array();
  const Eigen::Matrix4d M = cam.X_WC.matrix();
  for (int r = 0; r < 4; ++r) X.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return {{"width", k.width}, {"height", k.height},
          {"fx", k.fx},       {"fy", k.fy},
          {"cx", k.cx},       {"cy", k.cy},
          {"X_WC", X},        {"axes", "OpenCV: x right, y down, z forward"}};
}

// Applies the augmentations chosen for this variant; returns what was done.
json Augment(const bench::DatasetAugmentation& a, const std::string& variant, std::uint64_t seed,
             ImageRgb8* rgb, IdImage* mask) {
  Rng rng(seed);
  const bool expand = a.mode == bench::AugmentMode::kExpand;
  auto chosen = [&](const char* name, bool enabled, double p) {
    // Every draw happens whether or not it is used, so one choice never shifts the others.
    const bool hit = rng.P(p);
    return expand ? variant == name : enabled && hit;
  };
  const bool cut = chosen("cut", a.copy_cut.enabled, a.copy_cut.probability);
  const bool blur = chosen("blur", a.motion_blur.enabled, a.motion_blur.probability);
  const bool bright = chosen("bright", a.brightness.enabled, a.brightness.probability);
  const bool sharp = chosen("sharp", a.sharpen.enabled, a.sharpen.probability);
  json done = json::array();
  if (cut) {
    std::vector<CutRect> rects;
    json list = json::array();
    for (int i = 0; i < a.copy_cut.count; ++i) {
      CutRect r;
      const int w = static_cast<int>(std::lround(rng.U(a.copy_cut.size) * rgb->width));
      const int h = static_cast<int>(std::lround(rng.U(a.copy_cut.size) * rgb->height));
      r.x0 = rng.I(0, std::max(0, rgb->width - w));
      r.y0 = rng.I(0, std::max(0, rgb->height - h));
      r.x1 = r.x0 + w;
      r.y1 = r.y0 + h;
      r.grey = static_cast<int>(std::lround(rng.U(a.copy_cut.grey)));
      rects.push_back(r);
      list.push_back({{"x", r.x0}, {"y", r.y0}, {"w", w}, {"h", h}, {"grey", r.grey}});
    }
    CopyCut(rgb, mask, rects);
    done.push_back({{"kind", "copy_cut"}, {"rects", list}});
  }
  if (blur) {
    const double len = rng.U(a.motion_blur.length_px), ang = rng.U(a.motion_blur.angle_deg);
    MotionBlur(rgb, len, ang);
    done.push_back({{"kind", "motion_blur"}, {"length_px", len}, {"angle_deg", ang}});
  }
  if (bright) {
    const double f = rng.U(a.brightness.factor);
    Brightness(rgb, f);
    done.push_back({{"kind", "brightness"}, {"factor", f}});
  }
  if (sharp) {
    const double s = rng.U(a.sharpen.strength);
    Sharpen(rgb, s);
    done.push_back({{"kind", "sharpen"}, {"strength", s}});
  }
  return done;
}

// Wall time of a worker's phases, for the log only.
double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct MotRow {
  int frame = 0;
  Label label;
};

// Writes one render's images (one per variant) and returns the MOT rows of its original.
void EmitRender(const DatasetScene& scene, const Plan& plan, int unit, int render, View& view,
                int images_left, UnitFiles* files, std::vector<MotRow>* mot, json* unit_meta) {
  const bench::DatasetConfig& d = scene.dataset();
  const std::string split = kSplits[plan.unit_split[static_cast<std::size_t>(unit)]];
  const Image<std::uint16_t> depth_mm = io::DepthToMillimetres(view.depth);
  LabelPolicy policy;
  policy.min_visible_fraction = d.min_visible_fraction;
  policy.min_visible_pixels = d.min_visible_pixels;
  policy.flag_low_visibility = d.low_visibility == bench::LowVisibility::kFlag;
  const int w = view.rgb.width, h = view.rgb.height;
  for (std::size_t v = 0; v < plan.variants.size() && static_cast<int>(v) < images_left; ++v) {
    const std::string& variant = plan.variants[v];
    const std::string name = ImageName(unit, render, variant);
    ImageRgb8 rgb = view.rgb;
    IdImage mask = view.ids;
    const std::uint64_t aug_seed =
        StreamSeed(StreamSeed(scene.seed(), kUnitStream, static_cast<std::uint64_t>(unit)),
                   kAugmentStream, static_cast<std::uint64_t>(render * 16) + v);
    const json augmentations = Augment(d.augment, variant, aug_seed, &rgb, &mask);
    const std::vector<Label> labels = MakeLabels(mask, view.objects, policy);

    const std::string image_rel = "images/" + split + "/" + name + ".png";
    files->Bytes(image_rel, io::EncodePngRgb8(rgb));
    const std::string mask_rel = "masks/" + split + "/" + name + ".png";
    files->Bytes(mask_rel, io::EncodePngGray16(mask));
    const std::string depth_rel = "depth/" + split + "/" + name + ".png";
    files->Bytes(depth_rel, io::EncodePngGray16(depth_mm));
    std::string yolo;
    json objects = json::array();
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const Label& l = labels[i];
      if (l.Written()) yolo += YoloLine(l, w, h);
      json o = view.truth[i];
      o["class_id"] = l.object.class_id;
      o["class"] = plan.class_names[static_cast<std::size_t>(l.object.class_id)];
      o["instance_ids"] = l.object.ids;
      o["status"] = LabelStatusName(l.status);
      o["visible_pixels"] = l.pixels;
      o["visible_fraction"] = l.visible_fraction;
      o["full_area_px"] = l.object.full_area_px;
      if (l.pixels > 0) {
        o["bbox"] = {l.x0, l.y0, l.x1 - l.x0, l.y1 - l.y0};
        o["cut_by_border"] = l.cut_by_border;
      }
      if (l.Written()) {
        o["rle"] = {{"size", {h, w}}, {"counts", CompressRle(MaskRuns(mask, l))}};
      }
      objects.push_back(o);
    }
    files->Bytes("labels/" + split + "/" + name + ".txt", yolo);
    json meta = {{"image", image_rel},
                 {"mask", mask_rel},
                 {"depth", depth_rel},
                 {"split", split},
                 {"bench", plan.litchi ? "litchi" : "tube"},
                 {"unit", unit},
                 {"render", render},
                 {"variant", !variant.empty()        ? variant
                             : augmentations.empty() ? "original"
                                                     : "augmented"},
                 {"width", w},
                 {"height", h},
                 {"camera", CameraJson(view.camera)},
                 {"depth_units", "uint16 millimetres, 0 = invalid"},
                 {"mask_ids", plan.litchi ? "fruit i: 1 + i, stems 1000, leaves 2000+, branch "
                                            "3000, props 4000+, background 0"
                                          : "tube: its id, props 4000+, everything else 0"},
                 {"augmentations", augmentations},
                 {"objects", objects}};
    for (const auto& [k, val] : view.info.items()) meta[k] = val;
    files->Bytes("meta/" + name + ".json", meta.dump(1) + "\n");
    (*unit_meta)["images"].push_back({{"name", name}, {"split", split}});
    if (variant.empty() && mot) {
      for (const Label& l : labels) {
        if (l.pixels > 0 && l.object.track_id > 0) mot->push_back({render + 1, l});
      }
    }
  }
}

void WriteMotSequence(const Plan& plan, int unit, int frames, double fps, int w, int h,
                      const std::vector<MotRow>& rows, UnitFiles* files) {
  const std::string split = kSplits[plan.unit_split[static_cast<std::size_t>(unit)]];
  const std::string seq = SequenceName(unit);
  const std::string dir = std::string("mot/") + kMotBenchmark + "-" + split + "/" + seq;
  fs::create_directories(files->Full(dir + "/gt"));
  fs::create_directories(files->Full(dir + "/img1"));
  std::ostringstream ini;
  ini << "[Sequence]\nname=" << seq << "\nimDir=img1\nframeRate=" << fps << "\nseqLength=" << frames
      << "\nimWidth=" << w << "\nimHeight=" << h << "\nimExt=.png\n";
  files->Bytes(dir + "/seqinfo.ini", ini.str());
  // frame, id, bb_left, bb_top, bb_width, bb_height (1-based pixels, MOTChallenge), conf 1,
  // class (1: a labelled tube; 8, MOT's "distractor": visible but below the visibility
  // threshold, so evaluation neither rewards nor punishes tracking it), visibility.
  std::vector<MotRow> sorted = rows;
  std::stable_sort(sorted.begin(), sorted.end(), [](const MotRow& a, const MotRow& b) {
    return a.label.object.track_id != b.label.object.track_id
               ? a.label.object.track_id < b.label.object.track_id
               : a.frame < b.frame;
  });
  std::string gt;
  char buf[160];
  for (const MotRow& r : sorted) {
    const Label& l = r.label;
    std::snprintf(buf, sizeof buf, "%d,%d,%d,%d,%d,%d,1,%d,%.4f\n", r.frame, l.object.track_id,
                  l.x0 + 1, l.y0 + 1, l.x1 - l.x0, l.y1 - l.y0,
                  l.status == LabelStatus::kKept ? 1 : 8, l.visible_fraction);
    gt += buf;
  }
  files->Bytes(dir + "/gt/gt.txt", gt);
  for (int f = 0; f < frames; ++f) {
    char img[32];
    std::snprintf(img, sizeof img, "/img1/%06d.png", f + 1);
    files->Link("images/" + split + "/" + ImageName(unit, f, "") + ".png", dir + img);
  }
}

void RunTubeUnit(const DatasetScene& scene, const Plan& plan, int unit, std::uint64_t unit_seed,
                 UnitFiles* files, json* unit_meta, WorkerRenderers* renderers) {
  auto t0 = std::chrono::steady_clock::now();
  json used;
  const bench::TubeBenchConfig c = RandomizeTube(scene, unit_seed, &used);
  if (!renderers->tube) {
    const sim::RenderSize size = sim::TubeBenchRenderSize(c.rig.camera);
    renderers->tube =
        std::make_unique<sim::render::Renderer>(size.width, size.height, c.rig.gl_backend);
  }
  sim::TubeBenchRig rig(c.rig, c.seed, renderers->tube.get());
  double setup_s = Since(t0), render_s = 0.0, write_s = 0.0;
  (*unit_meta)["renderer"] = rig.RendererDescription();
  const int images = plan.ImagesIn(unit);
  const int per_render = static_cast<int>(plan.variants.size());
  const int renders = (images + per_render - 1) / per_render;
  std::vector<MotRow> mot;
  int w = 0, h = 0;
  for (int r = 0; r < renders; ++r) {
    t0 = std::chrono::steady_clock::now();
    sim::RigFrame f = rig.NextFrame();
    render_s += Since(t0);
    View v;
    v.rgb = std::move(f.sensor.rgb);
    v.depth = std::move(f.sensor.depth);
    v.ids = std::move(f.truth.ids);
    v.camera = f.sensor.camera;
    for (const sim::ObjectTruth& o : f.truth.objects) {
      LabelObject obj;
      obj.class_id = 0;
      obj.track_id = o.id;
      obj.ids = {static_cast<std::uint16_t>(o.id)};
      obj.full_area_px = o.silhouette_area_px;
      v.objects.push_back(obj);
      v.truth.push_back(
          {{"tube_id", o.id},
           {"diameter_m", o.diameter},
           {"center_W", Vec(o.center_W)},
           {"projected_box", {o.bbox_px[0], o.bbox_px[1], o.bbox_px[2], o.bbox_px[3]}}});
    }
    v.info = {{"time_s", SimTimeToSeconds(f.sensor.t_capture)},
              {"sequence", SequenceName(unit)},
              {"frame", r + 1},
              {"belt_speed_mps", f.truth.belt_speed},
              {"randomization", used}};
    w = v.rgb.width;
    h = v.rgb.height;
    t0 = std::chrono::steady_clock::now();
    EmitRender(scene, plan, unit, r, v, images - r * per_render, files, &mot, unit_meta);
    write_s += Since(t0);
  }
  t0 = std::chrono::steady_clock::now();
  WriteMotSequence(plan, unit, renders, c.rig.camera.fps, w, h, mot, files);
  write_s += Since(t0);
  (*unit_meta)["timing"] = {{"setup_s", setup_s}, {"render_s", render_s}, {"write_s", write_s}};
}

// The settled clusters of one litchi unit (the lab's one, or an orchard tree's) and the centre
// of all their fruits.
struct LitchiUnitScene {
  std::unique_ptr<sim::LitchiStage> stage;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

LitchiUnitScene SettleLitchiUnit(const bench::LitchiBenchConfig& base, std::uint64_t unit_seed) {
  LitchiUnitScene u;
  u.stage = std::make_unique<sim::LitchiStage>(base.world, base.orchard, unit_seed);
  u.stage->Settle();
  std::size_t fruits = 0;
  for (const sim::ClusterTruth& t : u.stage->truths()) {
    for (const Eigen::Vector3d& p : t.fruit_centres) u.centre += p;
    fruits += t.fruit_centres.size();
  }
  u.centre /= static_cast<double>(std::max<std::size_t>(1, fruits));
  return u;
}

// One cluster's labels in a view: its fruits (class 0, track id = instance id), the cluster
// (class 1: its fruits' pixels) and, with the stem class, its stems (class 2); with maturity
// classes ripe fruits 0, half-mature ones 1, and the cluster and stem one class further on.
void AddClusterLabels(const LitchiUnitScene& u, std::size_t c, const sim::ClusterViewTruth& vt,
                      const bench::LitchiBenchConfig& config, View* v) {
  const sim::ClusterTruth& truth = u.stage->truths()[c];
  const int shift = config.dataset.maturity_classes ? 1 : 0;
  LabelObject cluster;
  cluster.class_id = 1 + shift;
  for (const sim::FruitView& fv : vt.fruits) {
    const bool mature = u.stage->specs()[c].fruits[static_cast<std::size_t>(fv.fruit)].mature;
    LabelObject fruit;
    fruit.class_id = shift && !mature ? 1 : 0;
    fruit.track_id = vt.first_fruit_id + fv.fruit;
    fruit.ids = {static_cast<std::uint16_t>(vt.first_fruit_id + fv.fruit)};
    fruit.full_area_px = fv.projected_area_px;
    cluster.ids.push_back(fruit.ids[0]);
    cluster.full_area_px += fv.projected_area_px;
    v->objects.push_back(fruit);
    json t = {
        {"fruit", fv.fruit},
        {"center_W", Vec(truth.fruit_centres[static_cast<std::size_t>(fv.fruit)])},
        {"diameter_m", u.stage->specs()[c].fruits[static_cast<std::size_t>(fv.fruit)].diameter}};
    if (u.stage->orchard()) {
      t["cluster"] = c;
      t["mature"] = mature;
    }
    v->truth.push_back(t);
  }
  v->objects.push_back(cluster);
  json t = {{"picking_point_W", Vec(truth.picking_point_W)},
            {"picking_px", {vt.picking_px.x(), vt.picking_px.y()}},
            {"picking_in_image", vt.picking_in_image},
            {"scene_type", std::string(1, bench::MidlineTruthOf(vt, config).type)}};
  if (u.stage->orchard()) t["cluster"] = c;
  v->truth.push_back(t);
  if (config.dataset.stem_class) {
    LabelObject stem;
    stem.class_id = 2 + shift;
    stem.ids = {static_cast<std::uint16_t>(sim::kStemInstanceId + c)};
    v->objects.push_back(stem);
    v->truth.push_back(u.stage->orchard() ? json{{"cluster", c}} : json::object());
  }
}

void RunLitchiUnit(const DatasetScene& scene, const Plan& plan, int unit, std::uint64_t unit_seed,
                   UnitFiles* files, json* unit_meta, WorkerRenderers* renderers) {
  auto t0 = std::chrono::steady_clock::now();
  double setup_s = 0.0, render_s = 0.0, write_s = 0.0;
  bench::LitchiBenchConfig base = scene.litchi_config;
  base.seed = unit_seed;
  const LitchiUnitScene u = SettleLitchiUnit(base, unit_seed);
  const bench::DatasetConfig& d = base.dataset;
  const int images = plan.ImagesIn(unit);
  const int per_render = static_cast<int>(plan.variants.size());
  const int renders = (images + per_render - 1) / per_render;
  setup_s += Since(t0);  // generating and settling the clusters
  for (int r = 0; r < renders; ++r) {
    t0 = std::chrono::steady_clock::now();
    const std::uint64_t view_seed =
        StreamSeed(unit_seed, kRandomizeStream, static_cast<std::uint64_t>(r));
    json used;
    std::vector<sim::ClusterSpec> look = u.stage->specs();
    const bench::LitchiBenchConfig c = RandomizeLitchi(scene, view_seed, u.centre, &look, &used);
    if (!renderers->stereo) {
      const sim::RenderSize ss = sim::LitchiStereoRenderSize(c.rig),
                            rs = sim::LitchiRgbdRenderSize(c.rig);
      renderers->stereo =
          std::make_unique<sim::render::Renderer>(ss.width, ss.height, c.rig.gl_backend);
      renderers->rgbd =
          std::make_unique<sim::render::Renderer>(rs.width, rs.height, c.rig.gl_backend);
    }
    sim::LitchiRig rig(c.rig, c.seed, renderers->stereo.get(), renderers->rgbd.get());
    (*unit_meta)["renderer"] = rig.RendererDescription();
    sim::LitchiScene ls;
    ls.orchard = u.stage->orchard() ? &u.stage->tree() : nullptr;
    for (std::size_t i = 0; i < look.size(); ++i)
      ls.clusters.push_back({&look[i], &u.stage->poses()[i], &u.stage->truths()[i]});
    View v;
    std::vector<sim::ClusterViewTruth> clusters;
    if (d.camera == bench::DatasetCamera::kRgbd) {
      sim::RgbdFrame f = rig.RenderRgbd(ls, view_seed);
      v.rgb = std::move(f.rgb);
      v.depth = std::move(f.depth);
      v.camera = f.camera;
      v.ids = std::move(f.truth.ids);
      clusters = std::move(f.clusters);
    } else {
      const bool left = d.camera == bench::DatasetCamera::kLeft;
      sim::StereoFrame f = rig.RenderStereo(ls, view_seed, /*right=*/!left);
      v.rgb = std::move(left ? f.left : f.right);
      v.camera = left ? f.left_camera : f.right_camera;
      sim::ClusterViewTruth& vt = left ? f.left_truth : f.right_truth;
      v.depth = std::move(vt.depth);  // the stereo views carry true depth
      v.ids = std::move(vt.ids);
      clusters = std::move(left ? f.left_clusters : f.right_clusters);
    }
    for (std::size_t i = 0; i < clusters.size(); ++i) AddClusterLabels(u, i, clusters[i], c, &v);
    render_s += Since(t0);  // the rig's set-up included
    t0 = std::chrono::steady_clock::now();
    if (u.stage->orchard()) {
      v.info = {{"tree", unit}, {"clusters", u.stage->specs().size()}};
    } else {
      v.info = {{"cluster", unit}};
    }
    v.info["view"] = r;
    v.info["camera_name"] = bench::DatasetCameraName(d.camera);
    v.info["settled"] = u.stage->all_settled();
    if (!u.stage->orchard())
      v.info["settle_time_s"] = SimTimeToSeconds(u.stage->settle().front().time);
    v.info["randomization"] = used;
    EmitRender(scene, plan, unit, r, v, images - r * per_render, files, nullptr, unit_meta);
    write_s += Since(t0);
  }
  (*unit_meta)["timing"] = {{"setup_s", setup_s}, {"render_s", render_s}, {"write_s", write_s}};
}

}  // namespace

std::string WorkFile(int unit) {
  char buf[48];
  std::snprintf(buf, sizeof buf, ".work/unit_%05d.json", unit);
  return buf;
}

void RunUnit(const DatasetScene& scene, const Plan& plan, int unit, const fs::path& root,
             std::atomic<std::int64_t>* images, WorkerRenderers* renderers) {
  const std::uint64_t unit_seed =
      StreamSeed(scene.seed(), kUnitStream, static_cast<std::uint64_t>(unit));
  UnitFiles files(root);
  json meta = {{"unit", unit}, {"images", json::array()}};
  if (plan.litchi) {
    RunLitchiUnit(scene, plan, unit, unit_seed, &files, &meta, renderers);
  } else {
    RunTubeUnit(scene, plan, unit, unit_seed, &files, &meta, renderers);
  }
  meta["files"] = files.files();
  *images += static_cast<std::int64_t>(meta["images"].size());
  io::WriteFileAtomic((root / WorkFile(unit)).string(), meta.dump());
}

}  // namespace silbench::experiments::dataset_detail
