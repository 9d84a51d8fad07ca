#include "silbench/experiments/run_job.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "silbench/core/errors.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"

namespace silbench::experiments {
namespace {

cv::Mat ToMat(const ImageRgb8& im) {
  return cv::Mat(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data.data())).clone();
}
ImageRgb8 FromMat(const cv::Mat& m) {
  ImageRgb8 im(m.cols, m.rows, 3);
  for (int y = 0; y < m.rows; ++y)
    std::memcpy(&im.data[im.Index(0, y)], m.ptr(y), static_cast<std::size_t>(m.cols) * 3);
  return im;
}

bool StateAt(const std::vector<SignalEdgeRow>& edges, std::size_t* cursor, SimTime t, bool state) {
  while (*cursor < edges.size() && edges[*cursor].t <= t) state = edges[(*cursor)++].high;
  return state;
}

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

// One panel: laser (blue, upper) and PTA (red, lower) between t0 and t1.
void DrawPanel(cv::Mat& img, const cv::Rect& area, const BenchRunResult& r, SimTime t0, SimTime t1,
               const std::string& title) {
  const cv::Scalar kLaser(40, 90, 220), kPta(220, 50, 40), kAxis(60, 60, 60), kGrid(220, 220, 220);
  cv::rectangle(img, area, kAxis, 1);
  cv::putText(img, title, {area.x, area.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kAxis, 1,
              cv::LINE_AA);
  const double span = static_cast<double>(std::max<SimTime>(1, t1 - t0));
  auto X = [&](SimTime t) { return area.x + static_cast<int>((t - t0) / span * area.width); };
  // Time ticks.
  const double seconds = span * 1e-9;
  const double steps[] = {0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100};
  double step = steps[0];
  for (double s : steps) {
    step = s;
    if (seconds / s <= 10) break;
  }
  for (double ts = std::ceil(SimTimeToSeconds(t0) / step) * step; ts <= SimTimeToSeconds(t1);
       ts += step) {
    const int x = X(SecondsToSimTime(ts));
    cv::line(img, {x, area.y + 1}, {x, area.y + area.height - 1}, kGrid, 1);
    cv::putText(img, Fmt(step < 0.1 ? "%.2f" : "%.1f", ts), {x - 14, area.y + area.height + 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, kAxis, 1, cv::LINE_AA);
  }
  auto draw = [&](const std::vector<SignalEdgeRow>& edges, int lo, int hi,
                  const cv::Scalar& colour) {
    std::size_t cursor = 0;
    bool state = StateAt(edges, &cursor, t0, false);
    int x = area.x;
    for (; cursor < edges.size() && edges[cursor].t <= t1; ++cursor) {
      const int xe = X(edges[cursor].t);
      cv::line(img, {x, state ? hi : lo}, {xe, state ? hi : lo}, colour, 2);
      cv::line(img, {xe, lo}, {xe, hi}, colour, 2);
      x = xe;
      state = edges[cursor].high;
    }
    cv::line(img, {x, state ? hi : lo}, {area.x + area.width, state ? hi : lo}, colour, 2);
  };
  const int h = area.height;
  draw(r.laser, area.y + h / 2 - 10, area.y + 14, kLaser);
  draw(r.pta, area.y + h - 10, area.y + h / 2 + 14, kPta);
  cv::putText(img, "laser", {area.x + 6, area.y + h / 2 - 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              kLaser, 1, cv::LINE_AA);
  cv::putText(img, "PTA", {area.x + 6, area.y + h - 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kPta, 1,
              cv::LINE_AA);
}

}  // namespace

std::string SummaryJson(const BenchRunResult& r, const TubeBenchConfig& c) {
  const RunSummary& s = r.summary;
  nlohmann::ordered_json j;
  j["scene"] = c.source_file;
  j["seed"] = s.seed;
  j["diameter_m"] = c.rig.world.targets.list.empty() ? c.rig.world.targets.tube.diameter : 0.0;
  j["belt_speed_mps"] = c.rig.world.belt.speed;
  j["ptrig"] = s.ptrig;
  j["triggered"] = s.triggered;
  j["total"] = s.total;
  j["measured"] = s.measured;
  j["err_mean_m"] = s.err_mean_m;
  j["err_std_m"] = s.err_std_m;
  j["t_mean_s"] = s.t_mean_s;
  j["t_std_s"] = s.t_std_s;
  j["centre_offset_mean_m"] = s.centre_offset_mean_m;
  j["centre_offset_std_m"] = s.centre_offset_std_m;
  j["calibration_latency_s"] = s.calibration_latency_s;
  j["calibration_targets"] = s.calibration_targets;
  j["false_triggers"] = s.false_triggers;
  j["id_switches"] = s.id_switches;
  j["frames"] = s.frames;
  j["frames_dropped"] = s.frames_dropped;
  j["device_latency_ms"] = c.device.latency_ms;
  j["device_budget_ms"] = c.device.budget_ms;
  j["detector"] = "classical_hsv";
  return j.dump(2) + "\n";
}

std::string TargetsCsv(const BenchRunResult& r) {
  std::ostringstream targets;
  targets << std::setprecision(9)
          << "id,diameter_m,passed,triggered,track_id,id_switches,laser_rise_ns,laser_fall_ns,pta_"
             "rise_ns,"
             "pta_fall_ns,trigger_ns,v_mps,l1_m,l2_m,err_m,t_s,centre_offset_m\n";
  for (const TargetRecord& t : r.targets) {
    targets << t.id << ',' << t.diameter_m << ',' << t.passed << ',' << t.triggered << ','
            << t.track_id << ',' << t.id_switches << ',' << t.laser_rise << ',' << t.laser_fall
            << ',' << t.pta_rise << ',' << t.pta_fall << ',' << t.trigger_time << ',' << t.v_mps
            << ',' << t.l1_m << ',' << t.l2_m << ',' << t.err_m << ',' << t.t_s << ','
            << t.centre_offset_m << '\n';
  }
  return targets.str();
}

ImageRgb8 PlotTrace(const BenchRunResult& r, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int margin = 40;
  const int gap = 70;  // between the panels: tick labels of the upper, title of the lower
  const int panel_h = (height - 2 * margin - gap) / 2;
  DrawPanel(img, {margin, margin, width - 2 * margin, panel_h}, r, r.start, r.end,
            "laser and PTA signals, whole run (time in s)");
  const TargetRecord* first = nullptr;
  for (const TargetRecord& t : r.targets) {
    if (t.measured) {
      first = &t;
      break;
    }
  }
  if (first != nullptr) {
    const SimTime pad = 150'000'000;
    const SimTime t0 = std::min(first->laser_rise, first->pta_rise) - pad;
    const SimTime t1 = std::max(first->laser_fall, first->pta_fall) + pad;
    DrawPanel(img, {margin, margin + gap + panel_h, width - 2 * margin, panel_h}, r, t0, t1,
              "target " + std::to_string(first->id) + ": L1 = " + Fmt("%.1f", first->l1_m * 100) +
                  " cm (laser), L2 = " + Fmt("%.1f", first->l2_m * 100) +
                  " cm (PTA), Err = " + Fmt("%.2f", first->err_m * 100) + " cm");
  }
  return FromMat(img);
}

ImageRgb8 AnnotateFrame(const FrameView& v) {
  cv::Mat img = ToMat(v.frame->sensor.rgb);
  const perception::TriggerLine& l = *v.line;
  const cv::Scalar line_colour = v.pta_high ? cv::Scalar(230, 30, 30) : cv::Scalar(30, 200, 30);
  cv::line(img, {int(l.a.x()), int(l.a.y())}, {int(l.b.x()), int(l.b.y())}, line_colour, 2);
  for (const perception::Detection& d : *v.detections) {
    cv::rectangle(img, cv::Point(int(d.box.x0), int(d.box.y0)),
                  cv::Point(int(d.box.x1), int(d.box.y1)), cv::Scalar(255, 255, 0), 1);
  }
  for (const perception::Track& t : *v.tracks) {
    const perception::Box& b = t.kalman_box;
    cv::rectangle(img, cv::Point(int(b.x0), int(b.y0)), cv::Point(int(b.x1), int(b.y1)),
                  cv::Scalar(255, 0, 255), 2);
    cv::putText(img, "id " + std::to_string(t.id) + " " + Fmt("%.2f", t.score),
                {int(b.x0), int(b.y0) - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 0, 255),
                1, cv::LINE_AA);
  }
  const std::string status = "t = " + Fmt("%.3f", SimTimeToSeconds(v.frame->sensor.t_capture)) +
                             " s   PTA " + (v.pta_high ? "HIGH" : "low") +
                             (v.dropped ? "   frame dropped" : "");
  cv::putText(img, status, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 2,
              cv::LINE_AA);
  return FromMat(img);
}

std::string ExactNumber(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string TracksCsv(const std::vector<TrackRow>& rows) {
  std::string s =
      "frame,time_ns,track_id,det_x0,det_y0,det_x1,det_y1,kf_x0,kf_y0,kf_x1,kf_y1,score,matched\n";
  for (const TrackRow& row : rows) {
    const perception::Box& d = row.track.detection_box;
    const perception::Box& k = row.track.kalman_box;
    s += std::to_string(row.frame) + ',' + std::to_string(row.t) + ',' +
         std::to_string(row.track.id);
    for (double v : {d.x0, d.y0, d.x1, d.y1, k.x0, k.y0, k.x1, k.y1, row.track.score}) {
      s += ',' + ExactNumber(v);
    }
    s += row.track.matched_this_frame ? ",1\n" : ",0\n";
  }
  return s;
}

std::string DetectionsCsv(const std::vector<DetectionRow>& rows) {
  std::string s = "frame,time_ns,x0,y0,x1,y1,score,class\n";
  for (const DetectionRow& row : rows) {
    const perception::Box& b = row.detection.box;
    s += std::to_string(row.frame) + ',' + std::to_string(row.t);
    for (double v : {b.x0, b.y0, b.x1, b.y1, row.detection.score}) s += ',' + ExactNumber(v);
    s += ',' + std::to_string(row.detection.class_id) + '\n';
  }
  return s;
}

std::string FramesCsv(const std::vector<DeviceFrameRow>& rows) {
  std::string s = "frame,time_ns,processed,event_time_ns\n";
  for (const DeviceFrameRow& row : rows) {
    s += std::to_string(row.frame) + ',' + std::to_string(row.t) + ',' +
         (row.processed ? "1," + std::to_string(row.t_event) : std::string("0,")) + '\n';
  }
  return s;
}

std::string EventsCsv(const std::vector<perception::TriggerEvent>& triggers,
                      const std::vector<perception::SignalEdge>& edges) {
  std::string s = "time_ns,event,track_id,x_px,y_px\n";
  for (const perception::TriggerEvent& e : triggers) {
    s += std::to_string(e.t) + ",trigger," + std::to_string(e.track_id) + ',' +
         ExactNumber(e.crossing_px.x()) + ',' + ExactNumber(e.crossing_px.y()) + '\n';
  }
  for (const perception::SignalEdge& e : edges) {
    s += std::to_string(e.t) + (e.track_high ? ",rise," : ",fall,") + std::to_string(e.track_id) +
         ",,\n";
  }
  return s;
}

BenchRunResult RunBenchJob(const TubeBenchConfig& config, const RunJobOptions& options,
                           std::ostream& log) {
  io::CheckOutputDirUsable(options.out_dir);
  { sim::TubeBenchRig probe(config.rig, config.seed); }  // loads the assets: InputError before anything is written
  io::StagedOutputDir out(options.out_dir);
  if (options.video) std::filesystem::create_directories(out.Path("video"));

  BenchRunOptions run;
  run.progress = options.progress;
  if (options.video) {
    run.on_frame = [&](const FrameView& v) {
      char name[64];
      std::snprintf(name, sizeof(name), "video/frame_%06lld.png",
                    static_cast<long long>(v.frame->sensor.index));
      io::WritePngRgb8(out.Path(name), AnnotateFrame(v));
    };
  }
  const BenchRunResult r = RunBench(config, run);

  out.WriteText("summary.json", SummaryJson(r, config));
  out.WriteText("targets.csv", TargetsCsv(r));

  // The oscilloscope: both signals and the encoder on one time base.
  std::ostringstream trace;
  trace << std::setprecision(6) << "time_ns,laser,pta,belt_speed_mps\n";
  std::size_t li = 0, pi = 0, ei = 0;
  bool laser = false, pta = false;
  double speed = r.encoder.empty() ? 0.0 : r.encoder.front().second;
  for (std::int64_t k = 0;; ++k) {
    const SimTime t = r.start + TickTime(k, options.trace_rate_hz);
    if (t > r.end) break;
    laser = StateAt(r.laser, &li, t, laser);
    pta = StateAt(r.pta, &pi, t, pta);
    while (ei < r.encoder.size() && r.encoder[ei].first <= t) speed = r.encoder[ei++].second;
    trace << t << ',' << laser << ',' << pta << ',' << speed << '\n';
  }
  out.WriteText("trace.csv", trace.str());

  out.WriteText("tracks.csv", TracksCsv(r.tracks));
  out.WriteText("detections.csv", DetectionsCsv(r.detections));
  out.WriteText("frames.csv", FramesCsv(r.frames));
  out.WriteText("events.csv", EventsCsv(r.triggers, r.pta_track_edges));
  io::WritePngRgb8(out.Path("trace.png"), PlotTrace(r));
  out.Commit();
  const RunSummary& s = r.summary;
  log << "Ptrig " << s.triggered << "/" << s.total << " = " << s.ptrig << ", Err mean "
      << s.err_mean_m * 100 << " cm (std " << s.err_std_m * 100 << "), T mean " << s.t_mean_s * 1000
      << " ms, false triggers " << s.false_triggers << ", id switches " << s.id_switches
      << ", frames " << s.frames << " (dropped " << s.frames_dropped << ")\n";
  log << "wrote " << options.out_dir
      << "/summary.json, targets.csv, trace.csv, trace.png, tracks.csv, detections.csv, "
         "frames.csv, events.csv\n";
  return r;
}

}  // namespace silbench::experiments
