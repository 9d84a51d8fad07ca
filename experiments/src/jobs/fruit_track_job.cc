#include "silbench/experiments/jobs/fruit_track_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>
#include <sstream>

#include "jobs/fruit_track_tables.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/core/sensor_frame.h"
#include "silbench/experiments/build_info.h"
#include "silbench/experiments/formats/run_formats.h"
#include "silbench/experiments/report/plot.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/io/progress_line.h"
#include "silbench/perception/byte_tracker.h"
#include "silbench/perception/detector_error_model.h"
#include "silbench/perception/picking/fruit_detector.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/litchi_stage.h"
#include "silbench/sim/orchard.h"

namespace silbench::experiments {
namespace {

using fruit_track_tables::Fraction;
using fruit_track_tables::SequenceCsv;
using fruit_track_tables::Table3;
using fruit_track_tables::Table4;
using fruit_track_tables::ThresholdCsv;

constexpr std::uint64_t kFruitTrackStream = 0x66747263;  // "ftrc"
constexpr std::uint64_t kErrorStream = 0x66746572;       // "fter"
constexpr const char* kBenchmark = "SILBENCH-fruit";

// What one frame gave: the detector's boxes, and the truth for the scorer only.
struct FrameRecord {
  SimTime t = 0;
  std::vector<perception::Detection> detections;
  std::vector<bench::MotBox> truth;
  std::vector<int> truth_class;  // perception::kRipeFruit or kHalfMatureFruit, per truth box
};

struct SequenceData {
  FruitTrackSequence info;
  std::vector<FrameRecord> frames;
  std::vector<std::vector<bench::MotBox>> tracks;  // ByteTrack at the scene's settings, every class
};

int FrameCount(const bench::FruitTrackConfig& k) {
  return static_cast<int>(std::floor((k.span.max - k.span.min) / k.speed * k.fps + 1e-9)) + 1;
}

// Each fruit's visible box in the view (from the id image; edges, as detections are), its
// visible fraction and its class.
void TruthBoxes(const sim::RgbdFrame& f, const sim::OrchardSpec& tree, double min_visibility,
                FrameRecord* out) {
  const IdImage& ids = f.truth.ids;
  struct Extent {
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  };
  std::vector<Extent> ext(sim::kStemInstanceId);
  for (int y = 0; y < ids.height; ++y) {
    for (int x = 0; x < ids.width; ++x) {
      const std::uint16_t id = ids.at(x, y);
      if (id == 0 || id >= sim::kStemInstanceId) continue;
      Extent& e = ext[id];
      e.x0 = std::min(e.x0, x);
      e.y0 = std::min(e.y0, y);
      e.x1 = std::max(e.x1, x);
      e.y1 = std::max(e.y1, y);
    }
  }
  for (std::size_t c = 0; c < f.clusters.size(); ++c) {
    const sim::ClusterViewTruth& t = f.clusters[c];
    for (const sim::FruitView& v : t.fruits) {
      const int id = t.first_fruit_id + v.fruit;
      const Extent& e = ext[static_cast<std::size_t>(id)];
      if (v.visible_pixels <= 0 || e.x1 < 0) continue;
      bench::MotBox b;
      b.id = id;
      b.box = {static_cast<double>(e.x0), static_cast<double>(e.y0), static_cast<double>(e.x1 + 1),
               static_cast<double>(e.y1 + 1)};
      b.visibility = std::clamp(v.visible_fraction, 0.0, 1.0);
      b.distractor = v.visible_fraction < min_visibility;
      out->truth.push_back(b);
      out->truth_class.push_back(tree.clusters[c].fruits[static_cast<std::size_t>(v.fruit)].mature
                                     ? perception::kRipeFruit
                                     : perception::kHalfMatureFruit);
    }
  }
}

std::unique_ptr<perception::Detector> MakeFruitDetector(
    const bench::LitchiBenchConfig& config) try {
  const bench::FruitTrackConfig& k = config.fruit_track;
  if (k.detector.kind == perception::DetectorKind::kOnnx)
    return perception::MakeDetector(k.detector);
  const perception::FruitDetectorConfig c = k.ClassicalFruits(
      config.picking.fruit_split, bench::FruitSplitReferenceDistance() / k.distance);
  ValidatePrefixed("picking.fruit_", c.split);  // scaled to the distance; the loader: unscaled
  return std::make_unique<perception::FruitDetector>(c);
} catch (const ConfigError& e) {
  throw InputError(config.source_file, "fruit_track.distance", 0, e.what());
}

ImageRgb8 DrawFrame(const ImageRgb8& rgb, const FrameRecord& frame,
                    const std::vector<bench::MotBox>& tracks) {
  cv::Mat im(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data.data()));
  cv::Mat draw = im.clone();
  auto rect = [](const perception::Box& b) {
    return cv::Rect(cv::Point(static_cast<int>(b.x0), static_cast<int>(b.y0)),
                    cv::Point(static_cast<int>(b.x1), static_cast<int>(b.y1)));
  };
  for (std::size_t i = 0; i < frame.truth.size(); ++i) {
    const bench::MotBox& t = frame.truth[i];
    cv::rectangle(draw, rect(t.box),
                  t.distractor ? cv::Scalar(128, 128, 128) : cv::Scalar(255, 255, 255), 1);
  }
  for (const perception::Detection& d : frame.detections) {
    cv::rectangle(
        draw, rect(d.box),
        d.class_id == perception::kRipeFruit ? cv::Scalar(255, 230, 0) : cv::Scalar(0, 230, 255),
        1);
  }
  for (const bench::MotBox& t : tracks) {
    const Rgb c = SeriesColor(t.id);
    cv::rectangle(draw, rect(t.box), cv::Scalar(c[0], c[1], c[2]), 2);
    cv::putText(draw, std::to_string(t.id),
                cv::Point(static_cast<int>(t.box.x0), static_cast<int>(t.box.y0) - 3),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(c[0], c[1], c[2]), 1, cv::LINE_AA);
  }
  ImageRgb8 out(rgb.width, rgb.height, 3);
  std::copy(draw.data, draw.data + out.data.size(), out.data.begin());
  return out;
}

perception::ByteTrackConfig TrackerAt(const bench::FruitTrackConfig& k, double score, bool byte) {
  perception::ByteTrackConfig c = k.tracker;
  c.frame_rate = k.fps;
  c.track_thresh = score;
  c.new_track_thresh = std::min(1.0, score + 0.1);
  c.low_thresh = byte ? std::min(k.tracker.low_thresh, score) : score;
  return c;
}

// A tracker on the frames' detections of `cls` (-1: every class); tracks smaller than
// min_box_area are not output.
class FrameTracker {
 public:
  FrameTracker(const perception::ByteTrackConfig& config, int cls, double min_box_area)
      : tracker_(config), cls_(cls), min_box_area_(min_box_area) {}
  std::vector<bench::MotBox> Step(const FrameRecord& f) {
    std::vector<perception::Detection> dets;
    for (const perception::Detection& d : f.detections)
      if (cls_ < 0 || d.class_id == cls_) dets.push_back(d);
    std::vector<bench::MotBox> boxes;
    for (const perception::Track& t : tracker_.Update(dets, f.t)) {
      const perception::Box& b = t.kalman_box;
      if ((b.x1 - b.x0) * (b.y1 - b.y0) < min_box_area_) continue;
      bench::MotBox m;
      m.id = t.id;
      m.box = b;
      m.score = t.score;
      boxes.push_back(m);
    }
    return boxes;
  }

 private:
  perception::ByteTracker tracker_;
  int cls_;
  double min_box_area_;
};

std::vector<std::vector<bench::MotBox>> RunTracker(const std::vector<FrameRecord>& frames,
                                                   const perception::ByteTrackConfig& config,
                                                   int cls, double min_box_area) {
  FrameTracker tracker(config, cls, min_box_area);
  std::vector<std::vector<bench::MotBox>> out;
  for (const FrameRecord& f : frames) out.push_back(tracker.Step(f));
  return out;
}

bench::MotSequence Scored(const std::vector<FrameRecord>& frames,
                          const std::vector<std::vector<bench::MotBox>>& tracks, int cls) {
  bench::MotSequence s;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    bench::MotFrame m;
    for (std::size_t t = 0; t < frames[i].truth.size(); ++t)
      if (cls < 0 || frames[i].truth_class[t] == cls) m.truth.push_back(frames[i].truth[t]);
    m.tracks = tracks[i];
    s.push_back(std::move(m));
  }
  return s;
}

// One sequence: the tree settles, the breeze starts, the camera drives past; ByteTrack at the
// scene's settings follows the fruits as the frames come (images: each frame drawn with them).
SequenceData RunSequence(const bench::LitchiBenchConfig& config, int index, sim::LitchiRig* rig,
                         const perception::Detector& detector,
                         const perception::ByteTrackConfig& tracker_config,
                         const io::StagedOutputDir* images) {
  const bench::FruitTrackConfig& k = config.fruit_track;
  FrameTracker tracker(tracker_config, -1, k.min_box_area);
  SequenceData s;
  s.info.sequence = index;
  s.info.seed = StreamSeed(config.seed, kFruitTrackStream, static_cast<std::uint64_t>(index));
  sim::LitchiStage stage(config.world, config.orchard, s.info.seed);
  for (const sim::SettleResult& r : stage.Settle()) s.info.settled += r.settled;
  stage.Breeze(k.breeze, k.breeze_time);
  const sim::OrchardSpec& tree = stage.tree();
  s.info.clusters = stage.cluster_count();
  const int frames = FrameCount(k);
  s.info.frames = frames;
  const Eigen::Vector3d& centre = config.orchard.crown_centre;
  std::vector<char> seen_fruit(sim::kStemInstanceId, 0);
  // Three stages overlap: the physics steps to frame i + 1 on its own thread while the main
  // thread renders frame i from a copy of its poses, and frame i - 1's perception (detector,
  // truth, tracker, drawing) runs on a third. Each stage keeps its order, so the results are
  // those of one thread.
  const auto perceive = [&](int i, double t, const sim::RgbdFrame& f) {
    SensorFrame frame;
    frame.index = i;
    frame.t_capture = SecondsToSimTime(t);
    frame.rgb = f.rgb;
    frame.camera = f.camera;
    FrameRecord rec;
    rec.t = frame.t_capture;
    rec.detections = perception::ApplyDetectorErrors(k.detector.error_model,
                                                     StreamSeed(s.info.seed, kErrorStream), frame,
                                                     detector.Detect(frame));
    TruthBoxes(f, tree, k.min_visibility, &rec);
    for (std::size_t b = 0; b < rec.truth.size(); ++b) {
      char& seen = seen_fruit[static_cast<std::size_t>(rec.truth[b].id)];
      if (seen || rec.truth[b].distractor) continue;
      seen = 1;
      ++s.info.fruits;
      ++(rec.truth_class[b] == perception::kRipeFruit ? s.info.ripe : s.info.half_mature);
    }
    s.info.detections += static_cast<long long>(rec.detections.size());
    s.tracks.push_back(tracker.Step(rec));
    if (images) {
      char name[96];
      std::snprintf(name, sizeof(name), "images/seq_%03d/frame_%04d.png", index, i + 1);
      io::WritePngRgb8(images->Path(name), DrawFrame(f.rgb, rec, s.tracks.back()));
    }
    s.frames.push_back(std::move(rec));
  };
  rig->SetRgbdVideo(true);         // one drive: the camera's exposure follows from frame to frame
  rig->SetRgbdSensorDepth(false);  // the fruit detectors look at the colour only
  std::future<void> perceiving;
  stage.AdvanceTo(0);
  for (int i = 0; i < frames; ++i) {
    const double t = i / k.fps;
    // This frame's poses copied, the physics steps on to the next frame's while it renders.
    const std::vector<sim::ClusterSnapshot> poses = stage.poses();
    const std::vector<sim::ClusterTruth> truths = stage.truths();
    sim::LitchiScene scene = stage.Scene();
    for (std::size_t c = 0; c < scene.clusters.size(); ++c) {
      scene.clusters[c].pose = &poses[c];
      scene.clusters[c].truth = &truths[c];
    }
    std::future<void> stepping;
    if (i + 1 < frames) {
      stepping = std::async(std::launch::async, [&stage, next = (i + 1) / k.fps] {
        stage.AdvanceTo(SecondsToSimTime(next));
      });
    }
    rig->SetRgbdPosition(
        {centre.x() + k.span.min + k.speed * t, centre.y() - k.distance, k.height});
    rig->SetRgbdVelocity({k.speed, 0.0, 0.0});  // the platform drives along the row
    sim::RgbdFrame f = rig->RenderRgbd(
        scene, StreamSeed(s.info.seed, kFruitTrackStream, static_cast<std::uint64_t>(i)));
    if (stepping.valid()) stepping.get();
    if (perceiving.valid()) perceiving.get();  // frame i - 1's perception (and its exception)
    perceiving = std::async(std::launch::async,
                            [&perceive, i, t, frame = std::move(f)] { perceive(i, t, frame); });
  }
  if (perceiving.valid()) perceiving.get();
  return s;
}

bench::MotFrameBoxes ByFrame(const std::vector<std::vector<bench::MotBox>>& boxes) {
  bench::MotFrameBoxes out;
  for (std::size_t i = 0; i < boxes.size(); ++i) out[static_cast<std::int64_t>(i) + 1] = boxes[i];
  return out;
}

bench::MotFrameBoxes TruthByFrame(const std::vector<FrameRecord>& frames) {
  bench::MotFrameBoxes out;
  for (std::size_t i = 0; i < frames.size(); ++i)
    out[static_cast<std::int64_t>(i) + 1] = frames[i].truth;
  return out;
}

// MOTChallenge det.txt: frame, -1, left, top, w, h, score, -1, -1, -1 (1-based frames, pixels).
std::string DetText(const std::vector<FrameRecord>& frames) {
  std::ostringstream o;
  char line[160];
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (const perception::Detection& d : frames[i].detections) {
      std::snprintf(line, sizeof(line), "%zu,-1,%.2f,%.2f,%.2f,%.2f,%.4f,-1,-1,-1\n", i + 1,
                    d.box.x0 + 1.0, d.box.y0 + 1.0, d.box.x1 - d.box.x0, d.box.y1 - d.box.y0,
                    d.score);
      o << line;
    }
  }
  return o.str();
}

ImageRgb8 ThresholdPlot(const FruitTrackResult& r) {
  LineChart chart;
  chart.title = "Fruit tracking against the detection score threshold";
  chart.x_label = "detection score threshold";
  chart.y_label = "%";
  chart.y_min = 0.0;
  chart.y_max = 100.0;
  const char* names[4] = {"IDF1 ByteTrack", "IDF1 SORT-like", "MOTA ByteTrack", "MOTA SORT-like"};
  for (int s = 0; s < 4; ++s) {
    PlotSeries p;
    p.label = names[s];
    p.color = SeriesColor(s / 2);
    p.dashed = s % 2 == 1;
    for (const FruitTrackThreshold& t : r.thresholds) {
      const bench::TrackingMetrics& m = s % 2 == 0 ? t.byte : t.sort;
      p.x.push_back(t.score);
      p.y.push_back(100.0 * (s < 2 ? m.idf1 : m.mota));
    }
    chart.series.push_back(std::move(p));
  }
  return DrawLineChart(chart);
}

void CheckFruitTrackInputs(const bench::LitchiBenchConfig& config, const FruitTrackJobOptions& o) {
  if (o.sequences < 1 || o.sequences > 1000) {
    throw InputError("--sequences", "--sequences", 0,
                     "must be in [1, 1000], got " + std::to_string(o.sequences));
  }
  if (!config.orchard.enabled) {
    throw InputError(config.source_file, "orchard", 0,
                     "the fruit tracking needs an orchard: section (a tree of clusters), as in "
                     "scenes/litchi_orchard.yaml");
  }
}

// The sequences' tracking counts: all, ripe, half-mature; per score threshold BYTE and SORT.
struct FruitTrackCounts {
  explicit FruitTrackCounts(std::size_t thresholds) : byte(thresholds), sort(thresholds) {}
  std::vector<bench::TrackingCounts> ripe, half, all;
  std::vector<std::vector<bench::TrackingCounts>> byte, sort;
};

// One sequence scored: its line (ByteTrack's counts over every class); its counts into *counts.
FruitTrackSequence ScoreSequence(const SequenceData& s, const bench::FruitTrackConfig& k,
                                 const perception::ByteTrackConfig& paper,
                                 FruitTrackCounts* counts) {
  FruitTrackSequence info = s.info;
  info.byte = bench::CountTracking(Scored(s.frames, s.tracks, -1));
  counts->all.push_back(info.byte);
  counts->ripe.push_back(bench::CountTracking(
      Scored(s.frames, RunTracker(s.frames, paper, perception::kRipeFruit, k.min_box_area),
             perception::kRipeFruit)));
  counts->half.push_back(bench::CountTracking(
      Scored(s.frames, RunTracker(s.frames, paper, perception::kHalfMatureFruit, k.min_box_area),
             perception::kHalfMatureFruit)));
  for (std::size_t i = 0; i < k.score_thresholds.size(); ++i) {
    const double score = k.score_thresholds[i];
    counts->byte[i].push_back(bench::CountTracking(
        Scored(s.frames, RunTracker(s.frames, TrackerAt(k, score, true), -1, k.min_box_area), -1)));
    counts->sort[i].push_back(bench::CountTracking(Scored(
        s.frames, RunTracker(s.frames, TrackerAt(k, score, false), -1, k.min_box_area), -1)));
  }
  return info;
}

// The sequence `seq` in MOTChallenge's layout: mot/gt/ (seqinfo, gt, det) and mot/trackers/.
void WriteSequenceMot(const bench::LitchiBenchConfig& config, const std::string& seq,
                      const SequenceData& s, io::StagedOutputDir* out) {
  const bench::FruitTrackConfig& k = config.fruit_track;
  const std::string gt = std::string("mot/gt/") + kBenchmark + "/" + seq;
  std::filesystem::create_directories(out->Path(gt + "/gt"));
  std::filesystem::create_directories(out->Path(gt + "/det"));
  std::filesystem::create_directories(
      out->Path(std::string("mot/trackers/") + kBenchmark + "/bytetrack/data"));
  const sim::LitchiRgbdConfig& cam = config.rig.rgbd;
  out->WriteText(gt + "/seqinfo.ini", MotSeqinfo(seq, k.fps, s.info.frames, cam.width, cam.height));
  out->WriteText(gt + "/gt/gt.txt", MotGroundTruthText(TruthByFrame(s.frames)));
  out->WriteText(gt + "/det/det.txt", DetText(s.frames));
  out->WriteText(std::string("mot/trackers/") + kBenchmark + "/bytetrack/data/" + seq + ".txt",
                 MotTrackerText(ByFrame(s.tracks)));
}

// The seqmap of `sequences` sequences: "name", then seq_000, seq_001, ... one a line.
std::string SeqmapText(int sequences) {
  std::string names = "name\n";
  for (int q = 0; q < sequences; ++q) {
    char seq[32];
    std::snprintf(seq, sizeof(seq), "seq_%03d\n", q);
    names += seq;
  }
  return names;
}

// The run's files beside the sequences' (the seqmap, summary, tables, plot), then the commit.
void WriteFruitTrackFiles(const bench::LitchiBenchConfig& config, const FruitTrackJobOptions& o,
                          const FruitTrackResult& r, io::StagedOutputDir* out, std::ostream& log) {
  std::filesystem::create_directories(out->Path("mot/gt/seqmaps"));
  out->WriteText(std::string("mot/gt/seqmaps/") + kBenchmark + ".txt", SeqmapText(o.sequences));
  out->WriteText("summary.json", FruitTrackSummaryJson(config, r));
  out->WriteText("table3.md", Table3(r));
  out->WriteText("table4.md", Table4(config, r));
  out->WriteText("thresholds.csv", ThresholdCsv(r));
  out->WriteText("sequences.csv", SequenceCsv(r));
  io::WritePngRgb8(out->Path("table3.png"), ThresholdPlot(r));
  out->Commit();
  log << "wrote " << o.out_dir
      << "/summary.json, table3.md, table4.md, thresholds.csv, sequences.csv, table3.png, mot/"
      << (o.images ? ", images/" : "") << "\n";
}

}  // namespace

FruitTrackResult RunFruitTrackJob(const bench::LitchiBenchConfig& config,
                                  const FruitTrackJobOptions& o, std::ostream& log) {
  CheckFruitTrackInputs(config, o);
  const bench::FruitTrackConfig& k = config.fruit_track;
  std::unique_ptr<io::StagedOutputDir> out;
  if (!o.out_dir.empty()) out = std::make_unique<io::StagedOutputDir>(o.out_dir);
  const std::unique_ptr<perception::Detector> detector = MakeFruitDetector(config);
  sim::LitchiRig rig(config.rig, config.seed);
  log << "fruit-track: " << o.sequences << " sequences of " << FrameCount(k) << " frames (" << k.fps
      << " fps, camera " << k.distance << " m from the crown at " << k.speed << " m/s), detector "
      << detector->Name() << "\n";
  FruitTrackResult r;
  FruitTrackCounts counts(k.score_thresholds.size());
  io::ProgressLine progress(o.progress);
  const perception::ByteTrackConfig paper = TrackerAt(k, k.tracker.track_thresh, true);
  // Sequence q is scored (Table 3's trackers re-run) and its MOT files written on a thread while
  // q + 1 runs; one at a time and in order, so the counts are those of one thread.
  std::future<void> scoring;
  const auto scored = [&](int done) {
    if (!scoring.valid()) return;
    scoring.get();
    progress.Print("fruit-track: %d/%d sequences, %.1f s/sequence", done, o.sequences,
                   progress.elapsed_s() / done);
  };
  for (int q = 0; q < o.sequences; ++q) {
    char seq[32];
    std::snprintf(seq, sizeof(seq), "seq_%03d", q);
    if (out && o.images)
      std::filesystem::create_directories(out->Path(std::string("images/") + seq));
    SequenceData s =
        RunSequence(config, q, &rig, *detector, paper, out && o.images ? out.get() : nullptr);
    scored(q);
    scoring = std::async(std::launch::async, [&, name = std::string(seq), s = std::move(s)] {
      r.sequences.push_back(ScoreSequence(s, k, paper, &counts));
      if (out) WriteSequenceMot(config, name, s, out.get());
    });
  }
  scored(o.sequences);
  progress.End();
  r.all = bench::TrackingMetricsOf(counts.all);
  r.ripe = bench::TrackingMetricsOf(counts.ripe);
  r.half_mature = bench::TrackingMetricsOf(counts.half);
  for (std::size_t i = 0; i < k.score_thresholds.size(); ++i) {
    r.thresholds.push_back({k.score_thresholds[i], bench::TrackingMetricsOf(counts.byte[i]),
                            bench::TrackingMetricsOf(counts.sort[i])});
  }
  if (out) WriteFruitTrackFiles(config, o, r, out.get(), log);
  return r;
}

std::vector<std::pair<std::string, double>> FruitTrackMetrics(const FruitTrackResult& r) {
  const bench::TrackingCounts& c = r.all.counts;
  std::vector<std::pair<std::string, double>> m = {{"mota", r.all.mota},
                                                   {"idf1", r.all.idf1},
                                                   {"hota", r.all.hota},
                                                   {"motp", r.all.motp},
                                                   {"idsw", c.idsw},
                                                   {"mt_fraction", Fraction(c.mt, c.gt_ids)},
                                                   {"ml_fraction", Fraction(c.ml, c.gt_ids)}};
  for (const auto& [name, t] :
       {std::pair<std::string, const bench::TrackingMetrics*>{"ripe", &r.ripe},
        {"half_mature", &r.half_mature}}) {
    m.emplace_back(name + "_mota", t->mota);
    m.emplace_back(name + "_motp", t->motp);
    m.emplace_back(name + "_mt_fraction", Fraction(t->counts.mt, t->counts.gt_ids));
    m.emplace_back(name + "_ml_fraction", Fraction(t->counts.ml, t->counts.gt_ids));
    m.emplace_back(name + "_fruits", t->counts.gt_ids);
  }
  for (const FruitTrackThreshold& t : r.thresholds) {
    char s[16];
    std::snprintf(s, sizeof(s), "%.2f", t.score);
    m.emplace_back(std::string("byte_idf1_at_") + s, t.byte.idf1);
    m.emplace_back(std::string("byte_mota_at_") + s, t.byte.mota);
    m.emplace_back(std::string("sort_idf1_at_") + s, t.sort.idf1);
    m.emplace_back(std::string("sort_mota_at_") + s, t.sort.mota);
  }
  return m;
}

std::string FruitTrackSummaryJson(const bench::LitchiBenchConfig& config,
                                  const FruitTrackResult& r) {
  const bench::FruitTrackConfig& k = config.fruit_track;
  nlohmann::ordered_json j;
  j["scene"] = config.source_file;
  j["seed"] = config.seed;
  j["silbench"] = SilbenchVersion();
  j["git_commit"] = BuildGitCommit();
  j["detector"] = k.detector.kind == perception::DetectorKind::kOnnx
                      ? perception::DetectorLabel(k.detector)
                      : std::string("classical_fruits");
  j["error_model"] = k.detector.error_model.enabled;
  j["sequences"] = r.sequences.size();
  int frames = 0, fruits = 0, ripe = 0, half = 0;
  for (const FruitTrackSequence& s : r.sequences) {
    frames += s.frames;
    fruits += s.fruits;
    ripe += s.ripe;
    half += s.half_mature;
  }
  j["frames"] = frames;
  j["fruits"] = {{"all", fruits}, {"ripe", ripe}, {"half_mature", half}};
  j["drive"] = {{"distance_m", k.distance},
                {"span_m", {k.span.min, k.span.max}},
                {"speed_mps", k.speed},
                {"fps", k.fps},
                {"breeze_n", k.breeze}};
  j["tracker"] = {{"track_thresh", k.tracker.track_thresh},
                  {"track_buffer", k.tracker.track_buffer},
                  {"match_thresh", k.tracker.match_thresh},
                  {"min_box_area", k.min_box_area},
                  {"min_visibility", k.min_visibility}};
  for (const auto& [name, value] : FruitTrackMetrics(r)) {
    if (name.rfind("byte_", 0) == 0 || name.rfind("sort_", 0) == 0) continue;
    j["fruit_track"][name] = value;
  }
  j["table4"]["ripe"] = TrackingMetricsJson(r.ripe);
  j["table4"]["half_mature"] = TrackingMetricsJson(r.half_mature);
  j["table4"]["all"] = TrackingMetricsJson(r.all);
  for (const FruitTrackThreshold& t : r.thresholds) {
    nlohmann::ordered_json row;
    row["score"] = t.score;
    row["bytetrack"] = TrackingMetricsJson(t.byte);
    row["sort"] = TrackingMetricsJson(t.sort);
    j["table3"].push_back(row);
  }
  return j.dump(2) + "\n";
}

}  // namespace silbench::experiments
