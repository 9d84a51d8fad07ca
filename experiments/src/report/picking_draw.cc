#include "silbench/experiments/report/picking_draw.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace silbench::experiments {
namespace {

cv::Point P(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
}

}  // namespace

ImageRgb8 DrawPicking(const ImageRgb8& left, const perception::PickingResult& m,
                      const perception::PickingResult& mid, const sim::ClusterViewTruth& truth,
                      bool crop, int margin) {
  cv::Mat img =
      cv::Mat(left.height, left.width, CV_8UC3, const_cast<std::uint8_t*>(left.data.data()))
          .clone();
  const cv::Scalar kBox(255, 255, 255), kRoi(255, 200, 0), kCorner(0, 220, 255), kChosen(0, 255, 0),
      kHough(255, 0, 255), kP(0, 255, 0), kMid(255, 140, 0), kTruth(255, 255, 0);
  if (m.has_cluster) {
    cv::rectangle(
        img, cv::Rect(m.cluster_box.x, m.cluster_box.y, m.cluster_box.width, m.cluster_box.height),
        kBox, 1);
    cv::rectangle(img, cv::Rect(m.roi.x, m.roi.y, m.roi.width, m.roi.height), kRoi, 2);
  }
  for (const Eigen::Vector2d& c : m.corners) cv::circle(img, P(c), 2, kCorner, cv::FILLED);
  if (!m.corners.empty()) cv::circle(img, P(m.corner), 7, kChosen, 2);
  if (m.hough_line != Eigen::Vector4d::Zero()) {
    cv::line(img, P(m.hough_line.head<2>()), P(m.hough_line.tail<2>()), kHough, 2);
    // The picking line through the corner with the Hough slope.
    const Eigen::Vector2d d = (m.hough_line.tail<2>() - m.hough_line.head<2>()).normalized();
    cv::line(img, P(m.corner - 80.0 * d), P(m.corner + 80.0 * d), kHough, 1);
  }
  auto cross = [&](const Eigen::Vector2d& p, const cv::Scalar& col) {
    cv::drawMarker(img, P(p), col, cv::MARKER_CROSS, 22, 2);
  };
  if (m.found) cross(m.point, kP);
  if (mid.found) cv::drawMarker(img, P(mid.point), kMid, cv::MARKER_DIAMOND, 16, 2);
  if (truth.picking_in_image)
    cv::drawMarker(img, P(truth.picking_px), kTruth, cv::MARKER_STAR, 22, 2);
  cv::Rect area(0, 0, img.cols, img.rows);
  if (crop && truth.cluster_visible) {
    int x0 = static_cast<int>(truth.box_px[0]), y0 = static_cast<int>(truth.box_px[1]);
    int x1 = static_cast<int>(truth.box_px[2]), y1 = static_cast<int>(truth.box_px[3]);
    // Keep P', and both methods' points, in the picture.
    std::vector<Eigen::Vector2d> keep;
    if (truth.picking_in_image) keep.push_back(truth.picking_px);
    if (m.found) keep.push_back(m.point);
    if (mid.found) keep.push_back(mid.point);
    for (const Eigen::Vector2d& p : keep) {
      x0 = std::min(x0, static_cast<int>(p.x()));
      y0 = std::min(y0, static_cast<int>(p.y()));
      x1 = std::max(x1, static_cast<int>(p.x()));
      y1 = std::max(y1, static_cast<int>(p.y()));
    }
    area = cv::Rect(x0 - margin, y0 - margin, x1 - x0 + 2 * margin, y1 - y0 + 2 * margin) &
           cv::Rect(0, 0, img.cols, img.rows);
  }
  cv::Mat out = img(area).clone();
  const int y_text = 22;
  cv::putText(out, "+ method P   <> mid-line P   * true P'", {8, y_text}, cv::FONT_HERSHEY_SIMPLEX,
              0.55, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  if (!m.found) {
    cv::putText(out, "method: " + m.failure, {8, y_text + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(255, 80, 80), 1, cv::LINE_AA);
  }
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
