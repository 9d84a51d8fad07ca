// Small, deterministic charts for reports (drawn with OpenCV, no fonts from the system): line
// charts with markers and a legend, and filled contour plots of a function of two variables.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "silbench/core/image.h"

namespace silbench::experiments {

using Rgb = std::array<std::uint8_t, 3>;

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  Rgb color{31, 119, 180};
  bool dashed = false;  // e.g. a reference series
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  bool y_from_zero = true;
  double y_min = 0.0, y_max = 0.0;  // fixed y range when y_max > y_min
  std::vector<double> x_ticks;      // explicit ticks (empty: automatic)
};

// width x height px; points with a non-finite x or y are skipped.
ImageRgb8 DrawLineChart(const LineChart& chart, int width = 720, int height = 480);

struct ContourPoint {
  double x = 0.0, y = 0.0;
  std::string label;
};

struct ContourChart {
  std::string title, x_label, y_label, z_label;
  std::function<double(double, double)> f;  // z = f(x, y)
  double x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;
  int levels = 10;
  std::vector<ContourPoint> points;  // marked and labelled on top (the measured cells)
};

ImageRgb8 DrawContourChart(const ContourChart& chart, int width = 720, int height = 520);

// The palette the reports use for series i.
Rgb SeriesColor(int i);

// "Nice" tick positions covering [lo, hi] (about `count` of them, steps of 1, 2 or 5 x 10^k).
// An empty range (hi <= lo) is widened by 10 % of |lo| (by 1 when lo is 0) each way first.
std::vector<double> NiceTicks(double lo, double hi, int count = 6);

}  // namespace silbench::experiments
