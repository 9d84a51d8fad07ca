#include "silbench/experiments/report/picking_draw.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace silbench::experiments {
namespace {

cv::Point P(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
}

}  // namespace

namespace {

// One line of the legend band: a marker (or none) and its text in the marker's colour.
struct LegendLine {
  int marker = -1;  // cv::MarkerTypes; -1: text only
  cv::Scalar colour;
  std::string text;
};

// The K-means/Harris method's steps: cluster box, stem ROI, corners, the chosen one, the Hough
// line and the picking line through the corner with its slope.
void DrawKmeansHarrisSteps(const perception::PickingResult& m, cv::Mat* img) {
  const cv::Scalar kBox(255, 255, 255), kRoi(255, 200, 0), kCorner(0, 220, 255), kChosen(0, 255, 0),
      kHough(255, 0, 255);
  if (m.has_cluster) {
    cv::rectangle(
        *img, cv::Rect(m.cluster_box.x, m.cluster_box.y, m.cluster_box.width, m.cluster_box.height),
        kBox, 1);
    cv::rectangle(*img, cv::Rect(m.roi.x, m.roi.y, m.roi.width, m.roi.height), kRoi, 2);
  }
  for (const Eigen::Vector2d& c : m.corners) cv::circle(*img, P(c), 2, kCorner, cv::FILLED);
  if (!m.corners.empty()) cv::circle(*img, P(m.corner), 7, kChosen, 2);
  if (m.hough_line != Eigen::Vector4d::Zero()) {
    cv::line(*img, P(m.hough_line.head<2>()), P(m.hough_line.tail<2>()), kHough, 2);
    const Eigen::Vector2d d = (m.hough_line.tail<2>() - m.hough_line.head<2>()).normalized();
    cv::line(*img, P(m.corner - 80.0 * d), P(m.corner + 80.0 * d), kHough, 1);
  }
}

// The crop around the true cluster box that keeps P' and every method's point in the picture.
cv::Rect CropArea(const cv::Mat& img, const sim::ClusterViewTruth& truth,
                  const std::vector<Eigen::Vector2d>& points, int margin) {
  int x0 = static_cast<int>(truth.box_px[0]), y0 = static_cast<int>(truth.box_px[1]);
  int x1 = static_cast<int>(truth.box_px[2]), y1 = static_cast<int>(truth.box_px[3]);
  for (const Eigen::Vector2d& p : points) {
    x0 = std::min(x0, static_cast<int>(p.x()));
    y0 = std::min(y0, static_cast<int>(p.y()));
    x1 = std::max(x1, static_cast<int>(p.x()));
    y1 = std::max(y1, static_cast<int>(p.y()));
  }
  const cv::Rect area =
      cv::Rect(x0 - margin, y0 - margin, x1 - x0 + 2 * margin, y1 - y0 + 2 * margin) &
      cv::Rect(0, 0, img.cols, img.rows);
  return area.area() > 0 ? area : cv::Rect(0, 0, img.cols, img.rows);
}

// `picture` below a band holding the legend, both as wide as the wider of the two.
cv::Mat WithLegend(const cv::Mat& picture, const std::vector<LegendLine>& lines) {
  constexpr int kLine = 20, kPad = 8, kTextX = 30;
  constexpr double kScale = 0.5;
  int text_w = 0;
  for (const LegendLine& l : lines) {
    int base = 0;
    text_w =
        std::max(text_w, cv::getTextSize(l.text, cv::FONT_HERSHEY_SIMPLEX, kScale, 1, &base).width);
  }
  const int band = kPad + kLine * static_cast<int>(lines.size());
  cv::Mat out(picture.rows + band, std::max(picture.cols, kTextX + text_w + kPad), CV_8UC3,
              cv::Scalar(32, 32, 32));
  picture.copyTo(out(cv::Rect(0, band, picture.cols, picture.rows)));
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int y = kPad + kLine * static_cast<int>(i) + kLine / 2;
    if (lines[i].marker >= 0) cv::drawMarker(out, {14, y}, lines[i].colour, lines[i].marker, 14, 2);
    cv::putText(out, lines[i].text, {kTextX, y + 5}, cv::FONT_HERSHEY_SIMPLEX, kScale,
                lines[i].colour, 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace

ImageRgb8 DrawPicking(const ImageRgb8& left, const PickingDrawing& methods,
                      const sim::ClusterViewTruth& truth, bool crop, int margin) {
  cv::Mat img =
      cv::Mat(left.height, left.width, CV_8UC3, const_cast<std::uint8_t*>(left.data.data()))
          .clone();
  const cv::Scalar kFail(255, 80, 80);
  struct Method {
    const perception::PickingResult* result;
    int marker;
    cv::Scalar colour;
    const char* name;
  };
  const Method drawn[] = {
      {methods.kmeans_harris, cv::MARKER_CROSS, cv::Scalar(0, 255, 0), "K-means/Harris P"},
      {methods.midline, cv::MARKER_DIAMOND, cv::Scalar(255, 140, 0), "mid-line P"},
      {methods.normals, cv::MARKER_TRIANGLE_UP, cv::Scalar(255, 60, 200), "normals P"}};
  if (methods.kmeans_harris) DrawKmeansHarrisSteps(*methods.kmeans_harris, &img);
  std::vector<LegendLine> legend;
  std::vector<Eigen::Vector2d> points;
  for (const Method& m : drawn) {
    if (!m.result) continue;
    legend.push_back({m.marker, m.colour, m.name});
    if (m.result->found) {
      cv::drawMarker(img, P(m.result->point), m.colour, m.marker, 22, 2);
      points.push_back(m.result->point);
    }
  }
  const cv::Scalar kTruth(255, 255, 0);
  legend.push_back({cv::MARKER_STAR, kTruth, "true P'"});
  if (truth.picking_in_image) {
    cv::drawMarker(img, P(truth.picking_px), kTruth, cv::MARKER_STAR, 22, 2);
    points.push_back(truth.picking_px);
  }
  for (const Method& m : drawn) {
    if (m.result && !m.result->found)
      legend.push_back({-1, kFail, std::string(m.name) + " not found: " + m.result->failure});
  }
  const cv::Rect area = crop && truth.cluster_visible ? CropArea(img, truth, points, margin)
                                                      : cv::Rect(0, 0, img.cols, img.rows);
  const cv::Mat out = WithLegend(img(area), legend);
  ImageRgb8 result(out.cols, out.rows, 3);
  for (int y = 0; y < out.rows; ++y)
    std::memcpy(&result.data[result.Index(0, y)], out.ptr(y),
                static_cast<std::size_t>(out.cols) * 3);
  return result;
}

ImageRgb8 DrawPreposition(const ImageRgb8& left, const std::vector<PrepositionView>& detections,
                          const std::vector<perception::Box>& truth) {
  cv::Mat img =
      cv::Mat(left.height, left.width, CV_8UC3, const_cast<std::uint8_t*>(left.data.data()))
          .clone();
  auto rect = [](const perception::Box& b) {
    return cv::Rect(
        cv::Point(static_cast<int>(std::lround(b.x0)), static_cast<int>(std::lround(b.y0))),
        cv::Point(static_cast<int>(std::lround(b.x1)), static_cast<int>(std::lround(b.y1))));
  };
  for (const perception::Box& b : truth) cv::rectangle(img, rect(b), cv::Scalar(0, 255, 255), 1);
  for (const PrepositionView& d : detections) {
    const cv::Scalar col = d.paired ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 255, 0);
    cv::rectangle(img, rect(d.box), col, 3);
    if (!d.paired) continue;
    char text[64];
    if (d.true_m > 0.0) {
      std::snprintf(text, sizeof(text), "%.3f m (true %.3f)", d.measured_m, d.true_m);
    } else {
      std::snprintf(text, sizeof(text), "%.3f m (no cluster)", d.measured_m);
    }
    const cv::Point at(static_cast<int>(d.box.x0), std::max(20, static_cast<int>(d.box.y0) - 8));
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 4);
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.7, col, 2);
  }
  ImageRgb8 out(left.width, left.height, 3);
  std::memcpy(out.data.data(), img.data, out.data.size());
  return out;
}

}  // namespace silbench::experiments
