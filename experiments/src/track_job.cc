#include "silbench/experiments/track_job.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "silbench/core/errors.h"
#include "silbench/experiments/loop/bench_run.h"
#include "silbench/io/output_dir.h"
#include "silbench/experiments/run_job.h"
#include "silbench/perception/trigger_pipeline.h"

namespace silbench::experiments {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double Number(const std::string& path, int line, const std::string& cell, const char* what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(cell, &used);
    while (used < cell.size() && std::isspace(static_cast<unsigned char>(cell[used]))) ++used;
    if (used != cell.size() || !std::isfinite(v)) throw std::invalid_argument("junk");
    return v;
  } catch (const std::logic_error&) {
    throw InputError(path, what, line, "expected a number, got '" + cell + "'");
  }
}

struct Input {
  std::map<std::int64_t, std::vector<perception::Detection>> by_frame;
  std::map<std::int64_t, SimTime> time_of_frame;  // silbench CSV: the capture times it lists
  bool mot = false;
  std::int64_t detections = 0;
};

Input ReadDetections(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", 0, "cannot open the detections file");
  Input d;
  std::string line;
  int n = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (first) {
      first = false;
      if (line.rfind("frame,time_ns,x0,y0,x1,y1,score", 0) == 0) continue;  // silbench CSV
      d.mot = true;
    }
    const std::vector<std::string> c = SplitCsv(line);
    perception::Detection det;
    std::int64_t frame = 0;
    if (d.mot) {
      if (c.size() < 7) {
        throw InputError(path, "det.txt", n,
                         "expected frame, id, left, top, width, height, score[, ...]");
      }
      frame = static_cast<std::int64_t>(Number(path, n, c[0], "frame"));
      const double l = Number(path, n, c[2], "bb_left") - 1.0;  // 1-based pixels
      const double t = Number(path, n, c[3], "bb_top") - 1.0;
      const double w = Number(path, n, c[4], "bb_width"), h = Number(path, n, c[5], "bb_height");
      if (frame < 1) throw InputError(path, "frame", n, "MOTChallenge frames start at 1");
      if (w <= 0 || h <= 0) throw InputError(path, "bb_width", n, "box sizes must be > 0");
      det.box = {l, t, l + w, t + h};
      det.score = Number(path, n, c[6], "score");
    } else {
      if (c.size() != 8) {
        throw InputError(path, "detections.csv", n,
                         "expected frame,time_ns,x0,y0,x1,y1,score,class");
      }
      frame = static_cast<std::int64_t>(Number(path, n, c[0], "frame"));
      const SimTime t = static_cast<SimTime>(std::llround(Number(path, n, c[1], "time_ns")));
      auto [it, fresh] = d.time_of_frame.emplace(frame, t);
      if (!fresh && it->second != t) {
        throw InputError(path, "time_ns", n, "two times for frame " + std::to_string(frame));
      }
      det.box = {Number(path, n, c[2], "x0"), Number(path, n, c[3], "y0"),
                 Number(path, n, c[4], "x1"), Number(path, n, c[5], "y1")};
      det.score = Number(path, n, c[6], "score");
      det.class_id = static_cast<int>(Number(path, n, c[7], "class"));
      if (det.box.x1 <= det.box.x0 || det.box.y1 <= det.box.y0) {
        throw InputError(path, "x1", n, "a box needs x1 > x0 and y1 > y0");
      }
    }
    if (det.score < 0.0 || det.score > 1.0) {
      throw InputError(path, "score", n, "must be in [0, 1], got " + c[d.mot ? 6 : 6]);
    }
    d.by_frame[frame].push_back(det);
    ++d.detections;
  }
  return d;
}

std::vector<DeviceFrameRow> ReadFrames(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", 0, "cannot open the frames file");
  std::vector<DeviceFrameRow> rows;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1) {
      if (line.rfind("frame,time_ns,processed,event_time_ns", 0) != 0) {
        throw InputError(path, "header", 1, "expected frame,time_ns,processed,event_time_ns");
      }
      continue;
    }
    if (line.empty()) continue;
    const std::vector<std::string> c = SplitCsv(line);
    if (c.size() != 4) throw InputError(path, "frames.csv", n, "expected 4 columns");
    DeviceFrameRow r;
    r.frame = static_cast<std::int64_t>(Number(path, n, c[0], "frame"));
    r.t = static_cast<SimTime>(std::llround(Number(path, n, c[1], "time_ns")));
    r.processed = Number(path, n, c[2], "processed") != 0.0;
    r.t_event = r.processed
                    ? static_cast<SimTime>(std::llround(Number(path, n, c[3], "event_time_ns")))
                    : -1;
    if (!rows.empty() && r.frame <= rows.back().frame) {
      throw InputError(path, "frame", n, "frames must increase");
    }
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TrackJobOutcome RunTrackJob(const TubeBenchConfig& config, const TrackJobOptions& o,
                            std::ostream& log) {
  const Input input = ReadDetections(o.detections);
  std::string frames_path = o.frames;
  if (frames_path.empty() && !input.mot) {
    const fs::path beside = fs::path(o.detections).parent_path() / "frames.csv";
    if (fs::exists(beside)) frames_path = beside.string();
  }
  if (input.detections == 0 && frames_path.empty()) {
    // Without frames.csv there is no frame to process (a run that detected nothing has one).
    throw InputError(o.detections, "", 0, "no detections in the file, and no frames.csv");
  }
  std::vector<DeviceFrameRow> frames;
  const double fps = config.rig.camera.fps;
  const SimTime latency = static_cast<SimTime>(std::llround(config.device.latency_ms * 1e6));
  if (!frames_path.empty()) {
    frames = ReadFrames(frames_path);
  } else {
    // Every frame from the first to the last with detections, at the camera rate.
    const std::int64_t f0 = input.by_frame.begin()->first, f1 = input.by_frame.rbegin()->first;
    // MOTChallenge: frame f is captured at (f - 1) / fps; silbench: the listed capture times.
    const std::int64_t base = input.mot ? 1 : f0;
    const SimTime t0 = input.mot ? 0 : input.time_of_frame.at(f0);
    for (std::int64_t f = f0; f <= f1; ++f) {
      DeviceFrameRow r;
      r.frame = f;
      auto it = input.time_of_frame.find(f);
      r.t = it != input.time_of_frame.end()
                ? it->second
                : t0 + static_cast<SimTime>(std::llround((f - base) * 1e9 / fps));
      r.processed = true;
      r.t_event = r.t + latency;
      frames.push_back(r);
    }
  }
  // Every detection must belong to a frame the device processed, at the same time.
  {
    std::map<std::int64_t, const DeviceFrameRow*> rows;
    for (const DeviceFrameRow& f : frames) rows[f.frame] = &f;
    for (const auto& [frame, dets] : input.by_frame) {
      auto it = rows.find(frame);
      if (it == rows.end() || !it->second->processed) {
        throw InputError(frames_path.empty() ? o.detections : frames_path, "frame", 0,
                         "frame " + std::to_string(frame) +
                             " has detections but is not a processed frame there");
      }
      auto t = input.time_of_frame.find(frame);
      if (t != input.time_of_frame.end() && t->second != it->second->t) {
        throw InputError(frames_path, "time_ns", 0,
                         "frame " + std::to_string(frame) + " has another time in " + o.detections);
      }
    }
  }
  io::CheckOutputDirUsable(o.out_dir);

  perception::TriggerPipeline pipeline(config.pipeline, PipelineCameraOf(config.rig.camera));
  std::vector<TrackRow> track_rows;
  std::vector<perception::TriggerEvent> triggers;
  std::vector<perception::SignalEdge> edges;
  std::string mot;
  std::set<int> ids;
  TrackJobOutcome outcome;
  const std::vector<perception::Detection> none;
  for (const DeviceFrameRow& f : frames) {
    if (!f.processed) continue;
    ++outcome.frames;
    auto it = input.by_frame.find(f.frame);
    const perception::PipelineOutput out =
        pipeline.Track(it != input.by_frame.end() ? it->second : none, f.t, f.t_event);
    for (const perception::Track& tr : out.tracks) {
      track_rows.push_back({f.frame, f.t, tr});
      ids.insert(tr.id);
      const perception::Box& k = tr.kalman_box;
      char buf[200];
      std::snprintf(buf, sizeof buf, "%lld,%d,%.3f,%.3f,%.3f,%.3f,%.4f,-1,-1,-1\n",
                    static_cast<long long>(input.mot ? f.frame : f.frame + 1), tr.id, k.x0 + 1.0,
                    k.y0 + 1.0, k.width(), k.height(), tr.score);
      mot += buf;
    }
    triggers.insert(triggers.end(), out.pta.triggers.begin(), out.pta.triggers.end());
    edges.insert(edges.end(), out.pta.edges.begin(), out.pta.edges.end());
  }
  io::StagedOutputDir out(o.out_dir);
  out.WriteText("tracks.csv", TracksCsv(track_rows));
  out.WriteText("events.csv", EventsCsv(triggers, edges));
  fs::create_directories(out.Path("mot"));
  out.WriteText("mot/track.txt", mot);
  out.Commit();
  outcome.detections = input.detections;
  outcome.tracks = static_cast<int>(ids.size());
  outcome.triggers = static_cast<int>(triggers.size());
  log << "track: " << outcome.detections << " detections over " << outcome.frames
      << " processed frames" << (frames_path.empty() ? "" : " (frames from " + frames_path + ")")
      << " -> " << outcome.tracks << " tracks, " << outcome.triggers << " PTA triggers; wrote "
      << o.out_dir << "/tracks.csv, events.csv, mot/track.txt\n";
  return outcome;
}

}  // namespace silbench::experiments
