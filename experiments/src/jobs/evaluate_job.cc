#include "silbench/experiments/jobs/evaluate_job.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silbench/core/errors.h"
#include "silbench/experiments/formats/run_formats.h"
#include "silbench/experiments/report/plot.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/io/progress_line.h"
#include "silbench/perception/detector_config.h"
#include "silbench/perception/trigger_pipeline.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using perception::Detection;

constexpr const char* kMotBenchmark = "SILBENCH";

struct CocoImage {
  std::int64_t id = 0;
  std::string file;  // relative to images/SPLIT/
  std::vector<bench::TruthBox> truth;
  std::vector<double> visibility;  // of each truth box
};

template <typename T>
T Get(const json& j, const char* key, const std::string& file, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) {
    throw InputError(file, where + "." + key, 0, "missing");
  }
  try {
    return j.at(key).get<T>();
  } catch (const json::exception&) {
    throw InputError(file, where + "." + key, 0, "has the wrong type: " + j.at(key).dump());
  }
}

std::vector<CocoImage> ReadCocoSplit(const std::string& file) {
  std::string text;
  try {
    text = io::ReadFile(file);
  } catch (const std::runtime_error&) {
    throw InputError(file, "", 0,
                     "cannot read the split's COCO annotations (is this a `silbench dataset` "
                     "folder, and the split one of train, val, test?)");
  }
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(file, "", 0, std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object() || !root.contains("images") || !root["images"].is_array() ||
      !root.contains("annotations") || !root["annotations"].is_array()) {
    throw InputError(file, "", 0, "expected a COCO file with images and annotations arrays");
  }
  std::vector<CocoImage> images;
  std::map<std::int64_t, std::size_t> index;
  for (std::size_t i = 0; i < root["images"].size(); ++i) {
    const json& j = root["images"][i];
    const std::string where = "images[" + std::to_string(i) + "]";
    CocoImage im;
    im.id = Get<std::int64_t>(j, "id", file, where);
    im.file = Get<std::string>(j, "file_name", file, where);
    if (im.file.empty() || fs::path(im.file).is_absolute() ||
        im.file.find("..") != std::string::npos) {
      throw InputError(file, where + ".file_name", 0, "must be a plain name inside images/SPLIT/");
    }
    if (!index.emplace(im.id, images.size()).second) {
      throw InputError(file, where + ".id", 0, "duplicate image id " + std::to_string(im.id));
    }
    images.push_back(std::move(im));
  }
  for (std::size_t i = 0; i < root["annotations"].size(); ++i) {
    const json& j = root["annotations"][i];
    const std::string where = "annotations[" + std::to_string(i) + "]";
    const auto image = index.find(Get<std::int64_t>(j, "image_id", file, where));
    if (image == index.end()) {
      throw InputError(file, where + ".image_id", 0, "no image has this id");
    }
    const auto bbox = Get<std::vector<double>>(j, "bbox", file, where);
    if (bbox.size() != 4 || !(bbox[2] > 0.0) || !(bbox[3] > 0.0)) {
      throw InputError(file, where + ".bbox", 0, "expected [x, y, width, height] with sizes > 0");
    }
    const int category = Get<int>(j, "category_id", file, where);
    if (category < 1) throw InputError(file, where + ".category_id", 0, "must be >= 1");
    bench::TruthBox t;
    t.box = {bbox[0], bbox[1], bbox[0] + bbox[2], bbox[1] + bbox[3]};
    t.class_id = category - 1;
    t.crowd = j.contains("iscrowd") && Get<int>(j, "iscrowd", file, where) != 0;
    t.ignore = j.contains("flagged") && Get<bool>(j, "flagged", file, where);
    CocoImage& im = images[image->second];
    im.truth.push_back(t);
    im.visibility.push_back(
        j.contains("visible_fraction") ? Get<double>(j, "visible_fraction", file, where) : 1.0);
  }
  return images;
}

// The frame the detector sees: the image's pixels and, for depth gating, its depth (mm PNG).
SensorFrame LoadFrame(const std::string& image, const std::string& depth) {
  SensorFrame f;
  try {
    f.rgb = io::ReadPngRgb8(image);
    if (!depth.empty()) {
      const Image<std::uint16_t> mm = io::ReadPngGray16(depth);
      f.depth = DepthImage(mm.width, mm.height, 1, 0.0f);
      for (std::size_t i = 0; i < mm.data.size(); ++i) f.depth.data[i] = mm.data[i] * 0.001f;
    }
  } catch (const std::runtime_error& e) {
    throw InputError(image, "", 0, e.what());
  }
  return f;
}

std::pair<std::uint64_t, std::uint64_t> FileId(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {0, 0};
  return {static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)};
}

json MetricsJson(const bench::DetectionMetrics& m) {
  json j;
  j["images"] = m.images;
  j["truths"] = m.truths;
  j["detections"] = m.detections;
  j["precision"] = m.precision;
  j["recall"] = m.recall;
  j["ap50"] = m.ap50;
  j["ap75"] = m.ap75;
  j["ap50_95"] = m.ap50_95;
  return j;
}

// COCO's interpolated precision at recall 0, 0.05, ... up to the highest recall reached (the
// curve AP integrates, every fifth of its 101 points).
PlotSeries PrSeries(const bench::ClassDetectionMetrics& c, const std::string& name, Rgb color,
                    bool dashed) {
  PlotSeries s{name, {}, {}, color, dashed};
  const double reached = c.curve_recall.empty() ? 0.0 : c.curve_recall.back();
  for (std::size_t r = 0; r < c.precision_at_recall.size(); r += 5) {
    const double recall = r / 100.0;
    if (recall > reached + 1e-12) break;
    s.x.push_back(recall);
    s.y.push_back(c.precision_at_recall[r]);
  }
  return s;
}

ImageRgb8 PrPlot(const EvaluateOutcome& o, const std::string& label) {
  LineChart chart;
  chart.title = "Precision-recall at IoU 0.5 (COCO interpolation): " + label;
  chart.x_label = "recall";
  chart.y_label = "precision";
  chart.y_min = 0.0;
  chart.y_max = 1.02;
  const bool one_class = o.detection.classes.size() == 1;
  int i = 0;
  char name[64];
  for (const bench::ClassDetectionMetrics& c : o.detection.classes) {
    if (c.truths == 0) continue;
    if (one_class) {
      std::snprintf(name, sizeof name, "all: AP50 %.3f", c.ap50);
    } else {
      std::snprintf(name, sizeof name, "class %d: AP50 %.3f", c.class_id, c.ap50);
    }
    chart.series.push_back(PrSeries(c, name, SeriesColor(i++), false));
  }
  for (const VisibilityBucket& b : o.buckets) {
    for (const bench::ClassDetectionMetrics& c : b.metrics.classes) {
      if (c.truths == 0) continue;
      std::snprintf(name, sizeof name, "%svis %.0f-%.0f%%: %.3f",
                    one_class ? "" : ("c" + std::to_string(c.class_id) + " ").c_str(), 100.0 * b.lo,
                    100.0 * b.hi, c.ap50);
      chart.series.push_back(PrSeries(c, name, SeriesColor(i++), true));
    }
  }
  return DrawLineChart(chart, 900, 600);
}

void CheckOptions(const EvaluateOptions& o) {
  if (o.split != "train" && o.split != "val" && o.split != "test") {
    throw InputError("--split", "--split", 0, "must be train, val or test, got '" + o.split + "'");
  }
  for (std::size_t i = 0; i < o.buckets.size(); ++i) {
    if (!(o.buckets[i] > 0.0 && o.buckets[i] < 1.0) ||
        (i > 0 && o.buckets[i] <= o.buckets[i - 1])) {
      throw InputError("--buckets", "--buckets", 0,
                       "edges must increase strictly inside (0, 1), e.g. 0.25,0.5,0.75");
    }
  }
}

// The split's images through the detector: per image its detections beside its truth, the
// detections as a COCO results list, and which file each image is (the MOT sequences' img1/
// entries are hard links to these, so a sequence frame reuses its image's detections).
struct SplitDetections {
  std::vector<bench::ImageDetections> scored;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::size_t> by_file;
  json coco_results = json::array();
};

SplitDetections DetectSplit(const std::vector<CocoImage>& images, const fs::path& root,
                            const EvaluateOptions& o, bool depth, perception::Detector& detector) {
  SplitDetections out;
  io::ProgressLine progress(o.progress);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const CocoImage& im = images[i];
    const fs::path image = root / "images" / o.split / im.file;
    const fs::path depth_png = root / "depth" / o.split / im.file;
    bench::ImageDetections d;
    d.truth = im.truth;
    d.detections = detector.Detect(LoadFrame(image.string(), depth ? depth_png.string() : ""));
    for (const Detection& det : d.detections) {
      out.coco_results.push_back(
          {{"image_id", im.id},
           {"category_id", det.class_id + 1},
           {"bbox", {det.box.x0, det.box.y0, det.box.width(), det.box.height()}},
           {"score", det.score}});
    }
    out.by_file[FileId(image.string())] = i;
    out.scored.push_back(std::move(d));
    if (i % 20 == 0 || i + 1 == images.size()) {
      progress.Print("evaluate: %zu/%zu images", i + 1, images.size());
    }
  }
  progress.End();
  return out;
}

// COCO metrics with only the truths of one visibility range counted (the others ignored).
std::vector<VisibilityBucket> BucketMetrics(const std::vector<CocoImage>& images,
                                            const std::vector<bench::ImageDetections>& scored,
                                            const std::vector<double>& inner_edges) {
  std::vector<double> edges = {0.0};
  edges.insert(edges.end(), inner_edges.begin(), inner_edges.end());
  edges.push_back(1.0);
  std::vector<VisibilityBucket> buckets;
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    VisibilityBucket bucket;
    bucket.lo = edges[b];
    bucket.hi = edges[b + 1];
    const bool last = b + 2 == edges.size();
    std::vector<bench::ImageDetections> in_bucket = scored;
    for (std::size_t i = 0; i < images.size(); ++i) {
      for (std::size_t k = 0; k < in_bucket[i].truth.size(); ++k) {
        const double v = images[i].visibility[k];
        const bool inside = v >= bucket.lo && (v < bucket.hi || (last && v <= bucket.hi));
        if (!inside) in_bucket[i].truth[k].ignore = true;
      }
    }
    bucket.metrics = bench::EvaluateDetections(in_bucket);
    buckets.push_back(std::move(bucket));
  }
  return buckets;
}

// The split's sequences: det.txt, the tracker at the sequence's rate, scored on gt.txt; their
// files go into `dir`, the per-sequence metrics into the returned array.
json ScoreSequences(const bench::TubeBenchConfig& config, const fs::path& mot_split,
                    const std::string& split, const SplitDetections& found_in_split,
                    perception::Detector& detector, io::StagedOutputDir& dir,
                    EvaluateOutcome* out) {
  json per_sequence = json::array();
  std::vector<bench::TrackingCounts> counts;
  std::vector<fs::path> seqs;
  for (const fs::directory_entry& e : fs::directory_iterator(mot_split)) {
    if (e.is_directory()) seqs.push_back(e.path());
  }
  std::sort(seqs.begin(), seqs.end());
  const std::string split_dir = std::string(kMotBenchmark) + "-" + split;
  fs::create_directories(dir.Path("mot/trackers/" + split_dir + "/silbench/data"));
  for (const fs::path& seq : seqs) {
    const std::string name = seq.filename().string();
    const std::string ini_path = (seq / "seqinfo.ini").string();
    const MotSeqinfoData info = ReadMotSeqinfo(ini_path);
    perception::TriggerPipeline pipeline(config.pipeline, {info.fps, info.width, info.height});
    bench::MotFrameBoxes dets, tracks;
    for (std::int64_t f = 1; f <= info.length; ++f) {
      char img[32];
      std::snprintf(img, sizeof img, "img1/%06lld.png", static_cast<long long>(f));
      const std::string frame_path = (seq / img).string();
      const auto known = found_in_split.by_file.find(FileId(frame_path));
      const std::vector<Detection> found =
          known != found_in_split.by_file.end() && known->first.second != 0
              ? found_in_split.scored[known->second].detections
              : detector.Detect(LoadFrame(frame_path, ""));
      for (const Detection& d : found) dets[f].push_back({-1, d.box, false, d.score, 1.0});
      const SimTime t = static_cast<SimTime>(std::llround((f - 1) * 1e9 / info.fps));
      for (const perception::Track& tr : pipeline.Track(found, t, t).tracks) {
        tracks[f].push_back({tr.id, tr.kalman_box, false, tr.score, 1.0});
      }
    }
    const bench::MotFrameBoxes truth = ReadMotGroundTruth((seq / "gt" / "gt.txt").string());
    counts.push_back(bench::CountTracking(bench::MotSequenceOf(truth, tracks)));
    const std::string seq_dir = "mot/" + split_dir + "/" + name;
    fs::create_directories(dir.Path(seq_dir + "/det"));
    dir.WriteText(seq_dir + "/det/det.txt", MotTrackerText(dets));
    dir.WriteText(seq_dir + "/seqinfo.ini", io::ReadFile(ini_path));
    dir.WriteText("mot/trackers/" + split_dir + "/silbench/data/" + name + ".txt",
                  MotTrackerText(tracks));
    json s = json{{"sequence", name}};
    s.update(TrackingMetricsJson(bench::TrackingMetricsOf({counts.back()})));
    per_sequence.push_back(s);
  }
  out->sequences = static_cast<int>(seqs.size());
  out->tracking = bench::TrackingMetricsOf(counts);
  return per_sequence;
}

json MetricsFile(const bench::TubeBenchConfig& config, const EvaluateOptions& o,
                 const std::string& label, const EvaluateOutcome& out, const json* per_sequence) {
  json m;
  m["dataset"] = o.dataset;
  m["split"] = o.split;
  m["scene"] = config.source_file;
  m["detector"] = label;
  m["detection"] = MetricsJson(out.detection);
  json classes = json::array();
  for (const bench::ClassDetectionMetrics& c : out.detection.classes) {
    classes.push_back({{"class", c.class_id},
                       {"truths", c.truths},
                       {"detections", c.detections},
                       {"precision", c.precision},
                       {"recall", c.recall},
                       {"ap50", c.ap50},
                       {"ap75", c.ap75},
                       {"ap50_95", c.ap50_95}});
  }
  m["detection"]["classes"] = classes;
  json buckets = json::array();
  for (const VisibilityBucket& b : out.buckets) {
    json j = json{{"visible_fraction", {b.lo, b.hi}}};
    j.update(MetricsJson(b.metrics));
    buckets.push_back(j);
  }
  m["detection"]["visibility_buckets"] = buckets;
  if (per_sequence) {
    m["tracking"] = json{{"sequences", out.sequences}};
    m["tracking"].update(TrackingMetricsJson(out.tracking));
    m["tracking"]["per_sequence"] = *per_sequence;
  }
  return m;
}

void LogOutcome(const EvaluateOptions& o, const std::string& label, const EvaluateOutcome& out,
                bool tracking, const fs::path& mot_split, std::ostream& log) {
  char line[400];
  std::snprintf(line, sizeof line,
                "evaluate %s on %s/%s: %d images, %d truths, %d detections: precision %.3f, "
                "recall %.3f, AP50 %.3f, AP50-95 %.3f\n",
                label.c_str(), o.dataset.c_str(), o.split.c_str(), out.detection.images,
                out.detection.truths, out.detection.detections, out.detection.precision,
                out.detection.recall, out.detection.ap50, out.detection.ap50_95);
  log << line;
  for (const VisibilityBucket& b : out.buckets) {
    std::snprintf(line, sizeof line, "  visible %.2f-%.2f: %d truths, recall %.3f, AP50 %.3f\n",
                  b.lo, b.hi, b.metrics.truths, b.metrics.recall, b.metrics.ap50);
    log << line;
  }
  if (tracking) {
    std::snprintf(line, sizeof line,
                  "tracking on %d sequences: MOTA %.3f, MOTP %.3f, IDF1 %.3f, IDSW %d, HOTA %.3f "
                  "(DetA %.3f, AssA %.3f, LocA %.3f)\n",
                  out.sequences, out.tracking.mota, out.tracking.motp, out.tracking.idf1,
                  out.tracking.counts.idsw, out.tracking.hota, out.tracking.deta, out.tracking.assa,
                  out.tracking.loca);
    log << line;
  } else if (o.tracking) {
    log << "(no MOTChallenge sequences in " << mot_split.string() << ": tracking not scored)\n";
  }
  log << "wrote " << o.out_dir << "/metrics.json, detections_coco.json, pr.png"
      << (tracking ? ", mot/" : "") << "\n";
}

}  // namespace

EvaluateOutcome RunEvaluateJob(const bench::TubeBenchConfig& config, const EvaluateOptions& o,
                               std::ostream& log) {
  CheckOptions(o);
  const fs::path root(o.dataset);
  const std::string coco = (root / "annotations" / ("instances_" + o.split + ".json")).string();
  const std::vector<CocoImage> images = ReadCocoSplit(coco);
  for (const CocoImage& im : images) {
    const fs::path p = root / "images" / o.split / im.file;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      throw InputError(coco, "file_name", 0, "image not found: " + p.string());
  }
  const fs::path mot_split = root / "mot" / (std::string(kMotBenchmark) + "-" + o.split);
  const bool tracking = o.tracking && fs::is_directory(mot_split);
  io::CheckOutputDirUsable(o.out_dir);
  const perception::DetectorConfig& dc = config.pipeline.detector;
  const bool depth = dc.kind == perception::DetectorKind::kClassical && dc.classical.depth_gating;
  const std::unique_ptr<perception::Detector> detector = perception::MakeDetector(dc);
  const std::string label = perception::DetectorLabel(dc);

  EvaluateOutcome out;
  const SplitDetections found = DetectSplit(images, root, o, depth, *detector);
  out.detection = bench::EvaluateDetections(found.scored);
  out.buckets = BucketMetrics(images, found.scored, o.buckets);

  io::StagedOutputDir dir(o.out_dir);
  json per_sequence;
  if (tracking) {
    per_sequence = ScoreSequences(config, mot_split, o.split, found, *detector, dir, &out);
  }
  dir.WriteText(
      "metrics.json",
      MetricsFile(config, o, label, out, tracking ? &per_sequence : nullptr).dump(2) + "\n");
  dir.WriteText("detections_coco.json", found.coco_results.dump() + "\n");
  io::WritePngRgb8(dir.Path("pr.png"), PrPlot(out, label));
  dir.Commit();
  LogOutcome(o, label, out, tracking, mot_split, log);
  return out;
}

}  // namespace silbench::experiments
