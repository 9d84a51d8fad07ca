// Pictures of a closed-loop run: the oscilloscope trace (paper 004 Fig. 11) and annotated frames.
#include "silbench/experiments/report/trace_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>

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

bool StateAt(const std::vector<bench::SignalEdgeRow>& edges, std::size_t* cursor, SimTime t,
             bool state) {
  while (*cursor < edges.size() && edges[*cursor].t <= t) state = edges[(*cursor)++].high;
  return state;
}

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

// One panel: laser (blue, upper) and PTA (red, lower) between t0 and t1.
void DrawPanel(cv::Mat& img, const cv::Rect& area, const bench::BenchRunResult& r, SimTime t0,
               SimTime t1, const std::string& title) {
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
  auto draw = [&](const std::vector<bench::SignalEdgeRow>& edges, int lo, int hi,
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

ImageRgb8 PlotTrace(const bench::BenchRunResult& r, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int margin = 40;
  const int gap = 70;  // between the panels: tick labels of the upper, title of the lower
  const int panel_h = (height - 2 * margin - gap) / 2;
  DrawPanel(img, {margin, margin, width - 2 * margin, panel_h}, r, r.start, r.end,
            "laser and PTA signals, whole run (time in s)");
  const bench::TargetRecord* first = nullptr;
  for (const bench::TargetRecord& t : r.targets) {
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

ImageRgb8 AnnotateFrame(const bench::FrameView& v) {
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

}  // namespace silbench::experiments
