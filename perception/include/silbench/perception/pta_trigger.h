// The Positioning and Triggering Algorithm of paper 004 §2.1.2 (Eq. (1)-(2), Fig. 7) and its
// bench signal mode (§2.3).
//
// Trigger: for each track, the segment between its box centres in consecutive frames; the
// trigger fires when that segment properly crosses the virtual line AB (the two-sided orientation
// test built from Eq. (1)'s cross products), at most once per track id. Deterministic conventions:
// a centre lying exactly on the line AB counts as being on its positive side, so a centre that
// touches the line and returns fires nothing, and motion along the line never fires; a crossing
// through an endpoint A or B counts (the segment AB is closed).
//
// Signal (bench mode): per track, high while its box touches the segment AB — it rises when the
// line meets the box's leading edge and falls when the trailing edge leaves the line; the digital
// output is high while any track's signal is high.
//
// Update(tracks, t) -> events; t is the time to stamp (capture time + processing latency).
#pragma once

#include <Eigen/Core>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "silbench/core/sim_time.h"
#include "silbench/perception/detection.h"

namespace silbench::perception {

struct TriggerLine {
  Eigen::Vector2d a{0.0, 0.0};  // px
  Eigen::Vector2d b{0.0, 0.0};  // px
};

// The default line: vertical through the image centre, full height.
TriggerLine CentreVerticalLine(int width, int height);

// A track as the trigger sees it: an id and the box to use (detection or Kalman).
struct TrackBox {
  int id = 0;
  Box box;
};

struct TriggerEvent {
  SimTime t = 0;
  int track_id = 0;
  Eigen::Vector2d crossing_px = Eigen::Vector2d::Zero();  // where the centre path crossed AB
};

struct SignalEdge {
  SimTime t = 0;
  int track_id = 0;         // the track whose box started / stopped touching the line
  bool high = false;        // the combined output after this edge
  bool track_high = false;  // this track's own signal after this edge
};

struct PtaOutput {
  std::vector<TriggerEvent> triggers;
  std::vector<SignalEdge> edges;  // changes of per-track signals, ascending track id
  bool signal = false;            // combined output after this update
};

// Orientation of c relative to a→b: > 0 left (counter-clockwise in x-right/y-up), < 0 right.
double Orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);
// True when segments p0p1 and AB cross (see the conventions above).
bool CentrePathCrosses(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                       const TriggerLine& line);
// True when segment AB touches the box (closed).
bool LineTouchesBox(const TriggerLine& line, const Box& box);

class PtaTrigger {
 public:
  // `line` in image pixels, not checked here (TriggerConfig refuses A == B; such a line never
  // fires).
  explicit PtaTrigger(const TriggerLine& line);

  // `tracks`: this frame's boxes in pixels, any order; events and edges are stamped `t`.
  PtaOutput Update(const std::vector<TrackBox>& tracks, SimTime t);

  bool signal() const { return !high_.empty(); }
  const TriggerLine& line() const { return line_; }

 private:
  TriggerLine line_;
  std::map<int, Eigen::Vector2d> last_centre_;  // per track id
  std::set<int> fired_;
  std::set<int> high_;
};

}  // namespace silbench::perception
