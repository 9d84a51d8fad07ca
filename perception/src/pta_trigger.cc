#include "silbench/perception/pta_trigger.h"

#include <algorithm>

namespace silbench::perception {
namespace {

// Side of p relative to the line: +1 or -1, a point on the line counts as +1.
int Side(const TriggerLine& l, const Eigen::Vector2d& p) {
  return Orientation(l.a, l.b, p) >= 0.0 ? 1 : -1;
}

}  // namespace

TriggerLine CentreVerticalLine(int width, int height) {
  const double x = 0.5 * width;
  return TriggerLine{Eigen::Vector2d(x, 0.0), Eigen::Vector2d(x, height)};
}

double Orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

bool CentrePathCrosses(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const TriggerLine& l) {
  // Eq. (1)-(2): d1 = CiA x CiCi+1, d2 = CiB x CiCi+1; A and B on opposite sides of the path
  // (or one of them on it) ...
  const double d1 = Orientation(p0, p1, l.a);
  const double d2 = Orientation(p0, p1, l.b);
  if (p0 == p1) return false;
  const bool ab_split =
      (d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0) || ((d1 == 0.0) != (d2 == 0.0));
  // ... and the two centres on opposite sides of AB.
  return ab_split && Side(l, p0) != Side(l, p1);
}

bool LineTouchesBox(const TriggerLine& l, const Box& box) {
  // Liang-Barsky clipping of segment AB against the closed box.
  const Eigen::Vector2d d = l.b - l.a;
  double t0 = 0.0, t1 = 1.0;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {l.a.x() - box.x0, box.x1 - l.a.x(), l.a.y() - box.y0, box.y1 - l.a.y()};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0.0)
      t0 = std::max(t0, r);
    else
      t1 = std::min(t1, r);
    if (t0 > t1) return false;
  }
  return true;
}

PtaTrigger::PtaTrigger(const TriggerLine& line) : line_(line) {}

PtaOutput PtaTrigger::Update(const std::vector<TrackBox>& tracks, SimTime t) {
  PtaOutput out;
  std::vector<TrackBox> sorted = tracks;
  std::sort(sorted.begin(), sorted.end(),
            [](const TrackBox& a, const TrackBox& b) { return a.id < b.id; });
  std::set<int> now_high;
  for (const TrackBox& tb : sorted) {
    const Eigen::Vector2d c(tb.box.cx(), tb.box.cy());
    auto it = last_centre_.find(tb.id);
    if (it != last_centre_.end() && !fired_.count(tb.id) &&
        CentrePathCrosses(it->second, c, line_)) {
      // Crossing point of the centre path with AB.
      const Eigen::Vector2d d = c - it->second;
      const double denom = Orientation(Eigen::Vector2d::Zero(), d, line_.b - line_.a);
      double s = 0.5;
      if (denom != 0.0)
        s = Orientation(Eigen::Vector2d::Zero(), line_.a - it->second, line_.b - line_.a) / denom;
      out.triggers.push_back(TriggerEvent{t, tb.id, it->second + std::clamp(s, 0.0, 1.0) * d});
      fired_.insert(tb.id);
    }
    last_centre_[tb.id] = c;
    if (LineTouchesBox(line_, tb.box)) now_high.insert(tb.id);
  }
  // Per-track signal edges; a track that disappeared while high falls.
  std::set<int> ids = high_;
  ids.insert(now_high.begin(), now_high.end());
  std::set<int> state = high_;
  for (int id : ids) {
    const bool was = high_.count(id) > 0;
    const bool is = now_high.count(id) > 0;
    if (was == is) continue;
    if (is)
      state.insert(id);
    else
      state.erase(id);
    out.edges.push_back(SignalEdge{t, id, !state.empty(), is});
  }
  high_ = now_high;
  out.signal = !high_.empty();
  return out;
}

}  // namespace silbench::perception
