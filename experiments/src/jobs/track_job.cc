#include "silbench/experiments/jobs/track_job.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "silbench/bench/loop/bench_run.h"
#include "silbench/core/errors.h"
#include "silbench/experiments/formats/run_formats.h"
#include "silbench/io/output_dir.h"
#include "silbench/perception/trigger_pipeline.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;

// frames.csv: the one given, else the one beside a silbench detections file (if there is one).
std::string FramesPathOf(const TrackJobOptions& o, const RecordedDetections& input) {
  std::string frames_path = o.frames;
  if (frames_path.empty() && !input.mot) {
    const fs::path beside = fs::path(o.detections).parent_path() / "frames.csv";
    if (fs::exists(beside)) frames_path = beside.string();
  }
  return frames_path;
}

// det.txt inside a MOTChallenge sequence (SEQ/det/det.txt beside SEQ/seqinfo.ini): the
// sequence's frame rate and image size, not the scene camera's, into *camera; the seqinfo.ini
// read, or "" when there is none.
std::string ReadSequenceCamera(const TrackJobOptions& o, const RecordedDetections& input,
                               perception::PipelineCamera* camera) {
  std::string seqinfo;
  if (input.mot) {
    const fs::path det_dir = fs::path(o.detections).parent_path();
    const fs::path ini = det_dir.parent_path() / "seqinfo.ini";
    if (det_dir.filename() == "det" && fs::is_regular_file(ini)) {
      seqinfo = ini.string();
      const MotSeqinfoData info = ReadMotSeqinfo(seqinfo);
      *camera = {info.fps, info.width, info.height};
    }
  }
  return seqinfo;
}

// Every detection must belong to a frame the device processed, at the same time.
void CheckDetectionFrames(const RecordedDetections& input,
                          const std::vector<bench::DeviceFrameRow>& frames,
                          const std::string& frames_path, const TrackJobOptions& o) {
  std::map<std::int64_t, const bench::DeviceFrameRow*> rows;
  for (const bench::DeviceFrameRow& f : frames) rows[f.frame] = &f;
  for (const auto& [frame, dets] : input.by_frame) {
    auto it = rows.find(frame);
    if (it == rows.end() || !it->second->processed) {
      throw InputError(frames_path, "frame", 0,
                       "frame " + std::to_string(frame) + " of " + o.detections +
                           " has detections but is not a processed frame there");
    }
    auto t = input.time_of_frame.find(frame);
    if (t != input.time_of_frame.end() && t->second != it->second->t) {
      throw InputError(frames_path, "time_ns", 0,
                       "frame " + std::to_string(frame) + " has another time in " + o.detections);
    }
  }
}

// Frame f made up without frames.csv: processed, at its listed capture time or at the camera
// rate from frame `base` at t0, its results out `latency` later.
bench::DeviceFrameRow SynthesisedFrame(const RecordedDetections& input, std::int64_t f,
                                       std::int64_t base, SimTime t0, double fps, SimTime latency) {
  bench::DeviceFrameRow r;
  r.frame = f;
  auto it = input.time_of_frame.find(f);
  r.t = it != input.time_of_frame.end()
            ? it->second
            : t0 + static_cast<SimTime>(std::llround(static_cast<double>(f - base) * 1e9 / fps));
  r.processed = true;
  r.t_event = r.t + latency;
  return r;
}

// What the pipeline gave over the frames, as the files list it.
struct TrackRecord {
  std::vector<bench::TrackRow> track_rows;
  std::vector<perception::TriggerEvent> triggers;
  std::vector<perception::SignalEdge> edges;
  bench::MotFrameBoxes mot;
  std::set<int> ids;
};

// One device frame (skipped unless processed) through the pipeline, into *record.
void ProcessFrame(const bench::DeviceFrameRow& f, const RecordedDetections& input,
                  perception::TriggerPipeline* pipeline, TrackRecord* record,
                  TrackJobOutcome* outcome) {
  if (!f.processed) return;
  const std::vector<perception::Detection> none;
  ++outcome->frames;
  auto it = input.by_frame.find(f.frame);
  const perception::PipelineOutput out =
      pipeline->Track(it != input.by_frame.end() ? it->second : none, f.t, f.t_event);
  for (const perception::Track& tr : out.tracks) {
    record->track_rows.push_back({f.frame, f.t, tr});
    record->ids.insert(tr.id);
    record->mot[input.mot ? f.frame : f.frame + 1].push_back(
        {tr.id, tr.kalman_box, false, tr.score, 1.0});
  }
  record->triggers.insert(record->triggers.end(), out.pta.triggers.begin(), out.pta.triggers.end());
  record->edges.insert(record->edges.end(), out.pta.edges.begin(), out.pta.edges.end());
}

// tracks.csv, events.csv, mot/track.txt and, against a gt.txt, tracking.json (its metrics into
// *outcome), all or nothing.
void WriteTrackFiles(const TrackJobOptions& o, const TrackRecord& record,
                     const bench::MotFrameBoxes& truth, TrackJobOutcome* outcome) {
  io::StagedOutputDir out(o.out_dir);
  out.WriteText("tracks.csv", TracksCsv(record.track_rows));
  out.WriteText("events.csv", EventsCsv(record.triggers, record.edges));
  fs::create_directories(out.Path("mot"));
  out.WriteText("mot/track.txt", MotTrackerText(record.mot));
  if (!o.gt.empty()) {
    outcome->scored = true;
    outcome->tracking = bench::EvaluateTracking(bench::MotSequenceOf(truth, record.mot));
    out.WriteText("tracking.json", TrackingMetricsJson(outcome->tracking).dump(2) + "\n");
  }
  out.Commit();
}

void LogTrackOutcome(const TrackJobOptions& o, const TrackJobOutcome& outcome,
                     const perception::PipelineCamera& camera, const std::string& seqinfo,
                     const std::string& frames_path, std::ostream& log) {
  if (!seqinfo.empty()) log << "track: " << camera.fps << " fps from " << seqinfo << "\n";
  log << "track: " << outcome.detections << " detections over " << outcome.frames
      << " processed frames" << (frames_path.empty() ? "" : " (frames from " + frames_path + ")")
      << " -> " << outcome.tracks << " tracks, " << outcome.triggers << " PTA triggers; wrote "
      << o.out_dir << "/tracks.csv, events.csv, mot/track.txt"
      << (o.gt.empty() ? "" : ", tracking.json") << "\n";
  if (outcome.scored) {
    const bench::TrackingMetrics& m = outcome.tracking;
    log << "tracking against " << o.gt << ": MOTA " << m.mota << ", MOTP " << m.motp << ", IDF1 "
        << m.idf1 << ", IDSW " << m.counts.idsw << ", HOTA " << m.hota << " (DetA " << m.deta
        << ", AssA " << m.assa << ", LocA " << m.loca << ")\n";
  }
}

}  // namespace

TrackJobOutcome RunTrackJob(const bench::TubeBenchConfig& config, const TrackJobOptions& o,
                            std::ostream& log) {
  const RecordedDetections input = ReadDetectionsFile(o.detections);
  const std::string frames_path = FramesPathOf(o, input);
  if (input.detections == 0 && frames_path.empty()) {
    // Without frames.csv there is no frame to process (a run that detected nothing has one).
    throw InputError(o.detections, "", 0, "no detections in the file, and no frames.csv");
  }
  perception::PipelineCamera camera = bench::PipelineCameraOf(config.rig.camera);
  const std::string seqinfo = ReadSequenceCamera(o, input, &camera);
  std::vector<bench::DeviceFrameRow> frames;
  const double fps = camera.fps;
  const SimTime latency = static_cast<SimTime>(std::llround(config.device.latency_ms * 1e6));
  if (!frames_path.empty()) {
    frames = ReadFramesCsv(frames_path);
    CheckDetectionFrames(input, frames, frames_path, o);
  }
  // Without frames.csv: every frame from the first to the last with detections, at the camera
  // rate, made one at a time (a gap between frame numbers costs no memory).
  const std::int64_t f0 = input.by_frame.empty() ? 0 : input.by_frame.begin()->first;
  const std::int64_t f1 = input.by_frame.empty() ? -1 : input.by_frame.rbegin()->first;
  // MOTChallenge: frame f is captured at (f - 1) / fps; silbench: the listed capture times.
  const std::int64_t base = input.mot ? 1 : f0;
  const SimTime t0 = input.mot || input.by_frame.empty() ? 0 : input.time_of_frame.at(f0);
  const bench::MotFrameBoxes truth =
      o.gt.empty() ? bench::MotFrameBoxes{} : ReadMotGroundTruth(o.gt);
  io::CheckOutputDirUsable(o.out_dir);

  perception::TriggerPipeline pipeline(config.pipeline, camera);
  TrackRecord record;
  TrackJobOutcome outcome;
  if (!frames_path.empty()) {
    for (const bench::DeviceFrameRow& f : frames)
      ProcessFrame(f, input, &pipeline, &record, &outcome);
  } else {
    for (std::int64_t f = f0; f <= f1; ++f) {
      ProcessFrame(SynthesisedFrame(input, f, base, t0, fps, latency), input, &pipeline, &record,
                   &outcome);
    }
  }
  WriteTrackFiles(o, record, truth, &outcome);
  outcome.detections = input.detections;
  outcome.tracks = static_cast<int>(record.ids.size());
  outcome.triggers = static_cast<int>(record.triggers.size());
  LogTrackOutcome(o, outcome, camera, seqinfo, frames_path, log);
  return outcome;
}

}  // namespace silbench::experiments
