#include "silbench/experiments/report/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace silbench::experiments {
namespace {

// The image is RGB throughout: cv::Scalar(r, g, b).
cv::Scalar Colour(const Rgb& c) { return cv::Scalar(c[0], c[1], c[2]); }
const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225), kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

ImageRgb8 ToImage(const cv::Mat& m) {
  ImageRgb8 im(m.cols, m.rows, 3);
  for (int y = 0; y < m.rows; ++y)
    std::memcpy(&im.data[im.Index(0, y)], m.ptr(y), static_cast<std::size_t>(m.cols) * 3);
  return im;
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale, int align = 0,
          const cv::Scalar& colour = kInk, int thickness = 1) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, thickness, &base);
  if (align == 1) at.x -= size.width / 2;  // centred
  if (align == 2) at.x -= size.width;      // right-aligned
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

// Text turned 90 degrees counter-clockwise, centred on `centre`.
void VerticalText(cv::Mat& img, const std::string& s, cv::Point centre, double scale) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, 1, &base);
  cv::Mat strip(size.height + base + 4, size.width + 4, CV_8UC3, kWhite);
  cv::putText(strip, s, {2, size.height + 2}, kFont, scale, kInk, 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x = std::clamp(centre.x - turned.cols / 2, 0, img.cols - turned.cols);
  const int y = std::clamp(centre.y - turned.rows / 2, 0, img.rows - turned.rows);
  turned.copyTo(img(cv::Rect(x, y, turned.cols, turned.rows)));
}

std::string TickLabel(double v, double step) {
  int decimals = 0;
  while (decimals < 6 && std::abs(step * std::pow(10.0, decimals) -
                                  std::round(step * std::pow(10.0, decimals))) > 1e-6) {
    ++decimals;
  }
  if (std::abs(v) < step * 1e-9) v = 0.0;  // no "-0.0"
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

double NiceStep(double range, int count) {
  const double raw = range / std::max(1, count);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * mag >= raw * (1 - 1e-9)) return m * mag;
  }
  return 10.0 * mag;
}

struct Axis {
  double lo = 0.0, hi = 1.0, step = 0.2;
  std::vector<double> ticks;
};

Axis MakeAxis(double lo, double hi, int count, bool snap) {
  if (!(hi > lo)) {
    const double pad = std::abs(lo) > 0 ? 0.1 * std::abs(lo) : 1.0;
    lo -= pad;
    hi += pad;
  }
  Axis a;
  a.step = NiceStep(hi - lo, count);
  a.lo = snap ? std::floor(lo / a.step + 1e-9) * a.step : lo;
  a.hi = snap ? std::ceil(hi / a.step - 1e-9) * a.step : hi;
  for (double t = std::ceil(a.lo / a.step - 1e-9) * a.step; t <= a.hi + a.step * 1e-9; t += a.step)
    a.ticks.push_back(t);
  return a;
}

// Frame, grid, ticks and labels of a plot area; returns the mapping functions' parameters.
void DrawAxes(cv::Mat& img, const cv::Rect& area, const Axis& ax, const Axis& ay,
              const std::vector<double>& x_ticks, const std::string& x_label,
              const std::string& y_label) {
  auto X = [&](double x) {
    return area.x + static_cast<int>(std::lround((x - ax.lo) / (ax.hi - ax.lo) * area.width));
  };
  auto Y = [&](double y) {
    return area.y + area.height -
           static_cast<int>(std::lround((y - ay.lo) / (ay.hi - ay.lo) * area.height));
  };
  for (double t : ay.ticks) {
    cv::line(img, {area.x, Y(t)}, {area.x + area.width, Y(t)}, kGrid, 1);
    Text(img, TickLabel(t, ay.step), {area.x - 8, Y(t) + 5}, 0.45, 2);
  }
  const std::vector<double>& xt = x_ticks.empty() ? ax.ticks : x_ticks;
  const double xstep = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : ax.step;
  for (double t : xt) {
    cv::line(img, {X(t), area.y}, {X(t), area.y + area.height}, kGrid, 1);
    Text(img, TickLabel(t, std::min(xstep, ax.step)), {X(t), area.y + area.height + 20}, 0.45, 1);
  }
  cv::rectangle(img, area, kInk, 1);
  Text(img, x_label, {area.x + area.width / 2, area.y + area.height + 46}, 0.55, 1);
  VerticalText(img, y_label, {22, area.y + area.height / 2}, 0.55);
}

}  // namespace

Rgb SeriesColor(int i) {
  static const Rgb kPalette[] = {{31, 119, 180},  {214, 39, 40}, {44, 160, 44},   {255, 127, 14},
                                 {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {23, 190, 207}};
  return kPalette[static_cast<std::size_t>(i) % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

std::vector<double> NiceTicks(double lo, double hi, int count) {
  return MakeAxis(lo, hi, count, true).ticks;
}

ImageRgb8 DrawLineChart(const LineChart& c, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, kWhite);
  const int legend_w = 190;
  const cv::Rect area(80, 48, width - 80 - legend_w - 20, height - 48 - 70);
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
  double ymin = xmin, ymax = -xmin;
  for (const PlotSeries& s : c.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xmin = std::min(xmin, s.x[i]);
      xmax = std::max(xmax, s.x[i]);
      ymin = std::min(ymin, s.y[i]);
      ymax = std::max(ymax, s.y[i]);
    }
  }
  for (double t : c.x_ticks) {
    xmin = std::min(xmin, t);
    xmax = std::max(xmax, t);
  }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  const double xpad = xmax > xmin ? 0.06 * (xmax - xmin) : 0.0;
  Axis ax = MakeAxis(xmin - xpad, xmax + xpad, 6, false);
  Axis ay;
  if (c.y_max > c.y_min) {
    ay = MakeAxis(c.y_min, c.y_max, 6, false);
  } else {
    if (c.y_from_zero) ymin = std::min(0.0, ymin);
    ay = MakeAxis(ymin, ymax > ymin ? ymax + 0.08 * (ymax - ymin) : ymax, 6, true);
  }
  DrawAxes(img, area, ax, ay, c.x_ticks, c.x_label, c.y_label);
  Text(img, c.title, {area.x + area.width / 2, 28}, 0.62, 1, kInk, 1);
  auto P = [&](double x, double y) {
    return cv::Point(
        area.x + static_cast<int>(std::lround((x - ax.lo) / (ax.hi - ax.lo) * area.width)),
        area.y + area.height -
            static_cast<int>(std::lround((y - ay.lo) / (ay.hi - ay.lo) * area.height)));
  };
  int row = 0;
  for (const PlotSeries& s : c.series) {
    const cv::Scalar col = Colour(s.color);
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) pts.push_back(P(s.x[i], s.y[i]));
    }
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (!s.dashed) {
        cv::line(img, pts[i - 1], pts[i], col, 2, cv::LINE_AA);
        continue;
      }
      const cv::Point2d d = pts[i] - pts[i - 1];
      const double len = std::hypot(d.x, d.y);
      for (double a = 0; a < len; a += 12) {
        const double b = std::min(len, a + 7);
        cv::line(img, pts[i - 1] + cv::Point(cv::Point2d(d * (a / len))),
                 pts[i - 1] + cv::Point(cv::Point2d(d * (b / len))), col, 2, cv::LINE_AA);
      }
    }
    for (const cv::Point& p : pts) {
      if (s.dashed) {
        cv::rectangle(img, p - cv::Point(4, 4), p + cv::Point(4, 4), col, 2, cv::LINE_AA);
      } else {
        cv::circle(img, p, 5, col, cv::FILLED, cv::LINE_AA);
      }
    }
    // Legend entry.
    const int ly = area.y + 12 + 24 * row++;
    const int lx = area.x + area.width + 16;
    if (s.dashed) {
      cv::line(img, {lx, ly}, {lx + 10, ly}, col, 2, cv::LINE_AA);
      cv::line(img, {lx + 18, ly}, {lx + 28, ly}, col, 2, cv::LINE_AA);
    } else {
      cv::line(img, {lx, ly}, {lx + 28, ly}, col, 2, cv::LINE_AA);
      cv::circle(img, {lx + 14, ly}, 5, col, cv::FILLED, cv::LINE_AA);
    }
    Text(img, s.label, {lx + 36, ly + 5}, 0.45);
  }
  return ToImage(img);
}

ImageRgb8 DrawContourChart(const ContourChart& c, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, kWhite);
  const int bar_w = 110;
  const cv::Rect area(80, 48, width - 80 - bar_w - 20, height - 48 - 70);
  Axis ax = MakeAxis(c.x0, c.x1, 6, false);
  Axis ay = MakeAxis(c.y0, c.y1, 6, false);
  // Sample the function at every pixel of the plot area.
  cv::Mat z(area.height, area.width, CV_64F);
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  for (int r = 0; r < area.height; ++r) {
    const double y = ay.hi - (r + 0.5) / area.height * (ay.hi - ay.lo);
    for (int col = 0; col < area.width; ++col) {
      const double x = ax.lo + (col + 0.5) / area.width * (ax.hi - ax.lo);
      const double v = c.f(x, y);
      z.at<double>(r, col) = v;
      if (std::isfinite(v)) {
        zmin = std::min(zmin, v);
        zmax = std::max(zmax, v);
      }
    }
  }
  if (!std::isfinite(zmin)) zmin = 0, zmax = 1;
  const Axis az = MakeAxis(zmin, zmax, c.levels, true);
  const int bands = std::max(1, static_cast<int>(std::lround((az.hi - az.lo) / az.step)));
  auto band = [&](double v) {
    return std::clamp(static_cast<int>(std::floor((v - az.lo) / az.step)), 0, bands - 1);
  };
  // Filled bands in a perceptual colour map, iso-lines where the band changes.
  cv::Mat lut_in(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) lut_in.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
  cv::Mat lut_bgr;
  cv::applyColorMap(lut_in, lut_bgr, cv::COLORMAP_VIRIDIS);
  auto band_colour = [&](int b) {
    const int i = bands > 1 ? (b * 255) / (bands - 1) : 128;
    const cv::Vec3b bgr = lut_bgr.at<cv::Vec3b>(0, i);
    return cv::Vec3b(bgr[2], bgr[1], bgr[0]);
  };
  cv::Mat bidx(area.height, area.width, CV_32S);
  for (int r = 0; r < area.height; ++r)
    for (int col = 0; col < area.width; ++col) bidx.at<int>(r, col) = band(z.at<double>(r, col));
  for (int r = 0; r < area.height; ++r) {
    for (int col = 0; col < area.width; ++col) {
      const int b = bidx.at<int>(r, col);
      const bool edge = (col + 1 < area.width && bidx.at<int>(r, col + 1) != b) ||
                        (r + 1 < area.height && bidx.at<int>(r + 1, col) != b);
      img.at<cv::Vec3b>(area.y + r, area.x + col) = edge ? cv::Vec3b(30, 30, 30) : band_colour(b);
    }
  }
  DrawAxes(img, area, ax, ay, {}, c.x_label, c.y_label);
  // Grid lines were drawn over the bands: redraw only the frame on top.
  Text(img, c.title, {area.x + area.width / 2, 28}, 0.62, 1);
  auto P = [&](double x, double y) {
    return cv::Point(
        area.x + static_cast<int>(std::lround((x - ax.lo) / (ax.hi - ax.lo) * area.width)),
        area.y + area.height -
            static_cast<int>(std::lround((y - ay.lo) / (ay.hi - ay.lo) * area.height)));
  };
  for (const ContourPoint& p : c.points) {
    const cv::Point q = P(p.x, p.y);
    cv::circle(img, q, 5, kWhite, cv::FILLED, cv::LINE_AA);
    cv::circle(img, q, 5, kInk, 1, cv::LINE_AA);
    if (!p.label.empty()) {
      int base = 0;
      const cv::Size sz = cv::getTextSize(p.label, kFont, 0.42, 1, &base);
      // Right of the mark, or left of it in the right half of the plot.
      const bool left = q.x > area.x + area.width / 2;
      const int x = left ? q.x - 8 - sz.width - 6 : q.x + 8;
      const cv::Rect box(x, q.y - sz.height - 4, sz.width + 6, sz.height + base + 6);
      cv::rectangle(img, box & cv::Rect(0, 0, img.cols, img.rows), kWhite, cv::FILLED);
      Text(img, p.label, {x + 3, q.y}, 0.42);
    }
  }
  // Colour bar with the band boundaries.
  const cv::Rect bar(area.x + area.width + 24, area.y, 22, area.height);
  for (int b = 0; b < bands; ++b) {
    const int y0 = bar.y + bar.height - (b + 1) * bar.height / bands;
    const int y1 = bar.y + bar.height - b * bar.height / bands;
    const cv::Vec3b col = band_colour(b);
    cv::rectangle(img, cv::Rect(bar.x, y0, bar.width, y1 - y0), cv::Scalar(col[0], col[1], col[2]),
                  cv::FILLED);
  }
  cv::rectangle(img, bar, kInk, 1);
  for (int b = 0; b <= bands; ++b) {
    const int y = bar.y + bar.height - b * bar.height / bands;
    cv::line(img, {bar.x + bar.width, y}, {bar.x + bar.width + 4, y}, kInk, 1);
    Text(img, TickLabel(az.lo + b * az.step, az.step), {bar.x + bar.width + 7, y + 5}, 0.42);
  }
  Text(img, c.z_label, {bar.x + bar.width / 2, bar.y - 12}, 0.45, 1);
  return ToImage(img);
}

}  // namespace silbench::experiments
