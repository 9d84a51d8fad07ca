// Boxes and detections in image pixels (x right, y down; x0, y0 inclusive edges, x1, y1 exclusive).
#pragma once

#include <algorithm>

namespace silbench::perception {

struct Box {
  double x0 = 0.0;
  double y0 = 0.0;
  double x1 = 0.0;
  double y1 = 0.0;

  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  double area() const { return std::max(0.0, width()) * std::max(0.0, height()); }
  double cx() const { return 0.5 * (x0 + x1); }
  double cy() const { return 0.5 * (y0 + y1); }
};

// Intersection over union; 0 when the boxes do not overlap (so never 0 / 0).
inline double IoU(const Box& a, const Box& b) {
  const double iw = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double ih = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  if (iw <= 0.0 || ih <= 0.0) return 0.0;
  const double inter = iw * ih;
  return inter / (a.area() + b.area() - inter);
}

struct Detection {
  Box box;
  double score = 0.0;  // confidence in [0, 1]
  int class_id = 0;
};

}  // namespace silbench::perception
