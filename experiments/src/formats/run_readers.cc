// Reading back what a run (or a robot) logged: detections and the device's frames.
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "silbench/core/errors.h"
#include "silbench/core/parse.h"
#include "silbench/experiments/formats/run_formats.h"

namespace silbench::experiments {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double Number(const std::string& path, int line, const std::string& cell, const char* what) {
  std::size_t end = cell.size();
  while (end > 0 && std::isspace(static_cast<unsigned char>(cell[end - 1]))) --end;
  const std::optional<double> v = ParseDouble(cell.substr(0, end));
  // std::stod also reads hexadecimal ("0x10"), which no log writes.
  const bool hex = cell.find_first_of("xX") != std::string::npos;
  if (!v || !std::isfinite(*v) || hex) {
    throw InputError(path, what, line, "expected a number, got '" + cell + "'");
  }
  return *v;
}

std::int64_t WholeNumber(const std::string& path, int line, const std::string& cell,
                         const char* what, double lo, double hi) {
  const double v = Number(path, line, cell, what);
  if (v != std::floor(v) || v < lo || v > hi) {
    throw InputError(path, what, line,
                     "expected a whole number in [" + std::to_string(static_cast<long long>(lo)) +
                         ", " + std::to_string(static_cast<long long>(hi)) + "], got '" + cell +
                         "'");
  }
  return static_cast<std::int64_t>(v);
}

// Frame numbers and capture times of logs read back: whole numbers within these bounds.
constexpr double kMaxFrame = 1e7;    // 92 hours at 30 frames/s
constexpr double kMaxTimeNs = 1e18;  // 31 years

}  // namespace

RecordedDetections ReadDetectionsFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", 0, "cannot open the detections file");
  RecordedDetections d;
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
      frame = WholeNumber(path, n, c[0], "frame", 1, kMaxFrame);
      const double l = Number(path, n, c[2], "bb_left") - 1.0;  // 1-based pixels
      const double t = Number(path, n, c[3], "bb_top") - 1.0;
      const double w = Number(path, n, c[4], "bb_width"), h = Number(path, n, c[5], "bb_height");
      if (w <= 0 || h <= 0) throw InputError(path, "bb_width", n, "box sizes must be > 0");
      det.box = {l, t, l + w, t + h};
      det.score = Number(path, n, c[6], "score");
    } else {
      if (c.size() != 8) {
        throw InputError(path, "detections.csv", n,
                         "expected frame,time_ns,x0,y0,x1,y1,score,class");
      }
      frame = WholeNumber(path, n, c[0], "frame", 0, kMaxFrame);
      const SimTime t = WholeNumber(path, n, c[1], "time_ns", 0, kMaxTimeNs);
      auto [it, fresh] = d.time_of_frame.emplace(frame, t);
      if (!fresh && it->second != t) {
        throw InputError(path, "time_ns", n, "two times for frame " + std::to_string(frame));
      }
      det.box = {Number(path, n, c[2], "x0"), Number(path, n, c[3], "y0"),
                 Number(path, n, c[4], "x1"), Number(path, n, c[5], "y1")};
      det.score = Number(path, n, c[6], "score");
      det.class_id = static_cast<int>(WholeNumber(path, n, c[7], "class", 0, 1e6));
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

std::vector<bench::DeviceFrameRow> ReadFramesCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", 0, "cannot open the frames file");
  std::vector<bench::DeviceFrameRow> rows;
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
    bench::DeviceFrameRow r;
    r.frame = WholeNumber(path, n, c[0], "frame", 0, kMaxFrame);
    r.t = WholeNumber(path, n, c[1], "time_ns", 0, kMaxTimeNs);
    r.processed = WholeNumber(path, n, c[2], "processed", 0, 1) != 0;
    r.t_event = r.processed ? WholeNumber(path, n, c[3], "event_time_ns", 0, kMaxTimeNs) : -1;
    if (!rows.empty() && r.frame <= rows.back().frame) {
      throw InputError(path, "frame", n, "frames must increase");
    }
    rows.push_back(r);
  }
  if (n == 0) throw InputError(path, "", 0, "the frames file is empty (expected its header line)");
  if (rows.empty()) throw InputError(path, "", 0, "the frames file lists no frames");
  return rows;
}

}  // namespace silbench::experiments

namespace silbench::experiments {
namespace {

std::string Format(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

bool IsDistractorClass(int c) { return c == 2 || c == 7 || c == 8 || c == 12; }

}  // namespace

bench::MotFrameBoxes ReadMotGroundTruth(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", 0, "cannot open the ground-truth file");
  bench::MotFrameBoxes out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> c = SplitCsv(line);
    if (c.size() < 8) {
      throw InputError(path, "gt.txt", n,
                       "expected frame, id, left, top, width, height, conf, class[, visibility]");
    }
    const std::int64_t frame = WholeNumber(path, n, c[0], "frame", 1, kMaxFrame);
    bench::MotBox b;
    b.id = static_cast<int>(WholeNumber(path, n, c[1], "id", 0, 2e9));
    const double l = Number(path, n, c[2], "bb_left") - 1.0;
    const double t = Number(path, n, c[3], "bb_top") - 1.0;
    const double w = Number(path, n, c[4], "bb_width"), h = Number(path, n, c[5], "bb_height");
    if (w <= 0 || h <= 0) throw InputError(path, "bb_width", n, "box sizes must be > 0");
    b.box = {l, t, l + w, t + h};
    const double conf = Number(path, n, c[6], "conf");
    const int cls = static_cast<int>(WholeNumber(path, n, c[7], "class", -1, 1e6));
    if (c.size() > 8) b.visibility = Number(path, n, c[8], "visibility");
    if (conf == 0.0) continue;  // zero-marked: not evaluated
    b.distractor = IsDistractorClass(cls);
    if (cls != 1 && !b.distractor) continue;
    out[frame].push_back(b);
  }
  return out;
}

MotSeqinfoData ReadMotSeqinfo(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", 0, "cannot read the sequence's seqinfo.ini");
  std::map<std::string, std::pair<std::string, int>> kv;  // key -> (value, line)
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = {line.substr(eq + 1), n};
  }
  const auto number = [&](const char* key, double lo, double hi) {
    const auto it = kv.find(key);
    if (it == kv.end()) throw InputError(path, key, 0, "missing");
    const double v = Number(path, it->second.second, it->second.first, key);
    if (v < lo || v > hi) {
      throw InputError(
          path, key, it->second.second,
          "must be in [" + Format(lo) + ", " + Format(hi) + "], got " + it->second.first);
    }
    return v;
  };
  MotSeqinfoData d;
  d.fps = number("frameRate", 0.1, 1000.0);
  d.length = static_cast<std::int64_t>(number("seqLength", 1, 1e7));
  d.width = static_cast<int>(number("imWidth", 1, 1e5));
  d.height = static_cast<int>(number("imHeight", 1, 1e5));
  return d;
}

}  // namespace silbench::experiments
