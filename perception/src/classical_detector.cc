#include "silbench/perception/classical_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "silbench/core/config_error.h"

namespace silbench::perception {
namespace {

// Linear membership: 1 at the centre of [lo, hi], 0 at its ends.
double Membership(double v, double lo, double hi) {
  const double c = 0.5 * (lo + hi);
  const double half = 0.5 * (hi - lo);
  if (half <= 0.0) return v == c ? 1.0 : 0.0;
  return std::max(0.0, 1.0 - std::abs(v - c) / half);
}

// The pixels of `hsv` within the colour range (a wrapping hue range is the union of two).
cv::Mat InRange(const cv::Mat& hsv, const ClassicalDetectorConfig& c) {
  cv::Mat mask;
  if (c.hue_min <= c.hue_max) {
    cv::inRange(hsv, cv::Scalar(c.hue_min, c.sat_min, c.val_min),
                cv::Scalar(c.hue_max, c.sat_max, c.val_max), mask);
  } else {
    cv::Mat upper;
    cv::inRange(hsv, cv::Scalar(c.hue_min, c.sat_min, c.val_min),
                cv::Scalar(180, c.sat_max, c.val_max), mask);
    cv::inRange(hsv, cv::Scalar(0, c.sat_min, c.val_min),
                cv::Scalar(c.hue_max, c.sat_max, c.val_max), upper);
    cv::bitwise_or(mask, upper, mask);
  }
  return mask;
}

}  // namespace

double ColourMembership(double hue, double sat, double val, const ClassicalDetectorConfig& c) {
  const bool wrap = c.hue_min > c.hue_max;
  const bool hue_in =
      wrap ? (hue >= c.hue_min || hue <= c.hue_max) : (hue >= c.hue_min && hue <= c.hue_max);
  if (!hue_in || sat < c.sat_min || sat > c.sat_max || val < c.val_min || val > c.val_max) {
    return 0.0;
  }
  const double hue_span = wrap ? (180.0 - c.hue_min + c.hue_max) : (c.hue_max - c.hue_min);
  const double dh =
      wrap ? (hue >= c.hue_min ? hue - c.hue_min : hue + 180.0 - c.hue_min) : hue - c.hue_min;
  return std::sqrt(Membership(dh, 0.0, hue_span) *
                   std::max(Membership(sat, c.sat_min, c.sat_max), 0.5));
}

Image<std::uint8_t> ColourMask(const ImageRgb8& im, const ClassicalDetectorConfig& c) {
  if (im.empty() || im.channels != 3) throw std::invalid_argument("ColourMask needs RGB");
  const cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data.data()));
  cv::Mat hsv;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  const cv::Mat mask = InRange(hsv, c);
  Image<std::uint8_t> out(im.width, im.height, 1);
  for (int y = 0; y < im.height; ++y)
    std::copy(mask.ptr<std::uint8_t>(y), mask.ptr<std::uint8_t>(y) + im.width,
              &out.data[static_cast<std::size_t>(y) * im.width]);
  return out;
}

void ClassicalDetectorConfig::Validate() const {
  using check::InRange;
  InRange("hue_min", hue_min, 0.0, 180.0);
  InRange("hue_max", hue_max, 0.0, 180.0);
  InRange("sat_min", sat_min, 0.0, 255.0);
  InRange("sat_max", sat_max, sat_min, 255.0);
  InRange("val_min", val_min, 0.0, 255.0);
  InRange("val_max", val_max, val_min, 255.0);
  InRange("open_px", open_px, 0, 51);
  InRange("close_px", close_px, 0, 51);
  InRange("min_area_px", min_area_px, 1.0, 1e7);
  check::Positive("max_area_fraction", max_area_fraction, 1.0);
  check::Positive("min_aspect", min_aspect, 100.0);
  InRange("max_aspect", max_aspect, min_aspect, 100.0);
  InRange("min_score", min_score, 0.0, 1.0);
  InRange("min_depth", min_depth, 0.0, 100.0);
  InRange("max_depth", max_depth, min_depth, 100.0);
}

ClassicalDetector::ClassicalDetector(const ClassicalDetectorConfig& config)
    : config_(RequireValid(config, "ClassicalDetectorConfig")) {}

std::vector<Detection> ClassicalDetector::Detect(const SensorFrame& frame) const {
  const ClassicalDetectorConfig& c = config_;
  const ImageRgb8& im = frame.rgb;
  if (im.empty() || im.channels != 3) throw std::invalid_argument("Detect needs an RGB frame");
  const cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data.data()));
  cv::Mat hsv;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);

  // Colour mask (vectorised range test).
  cv::Mat mask = InRange(hsv, c);
  const cv::Mat in_range = mask.clone();
  if (c.open_px > 0) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(c.open_px, c.open_px)));
  }
  if (c.close_px > 0) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(c.close_px, c.close_px)));
  }
  // Components as external contours (8-connected; much cheaper than labelling every pixel):
  // each component's own pixels are its filled contour AND the mask, inside its box.
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const double max_area = c.max_area_fraction * im.width * im.height;
  std::vector<Detection> out;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    const cv::Rect r = cv::boundingRect(contours[i]);
    if (static_cast<double>(r.area()) < c.min_area_px) continue;  // the area is at most the box
    const double aspect = static_cast<double>(r.width) / r.height;
    if (aspect < c.min_aspect || aspect > c.max_aspect) continue;
    cv::Mat own(r.size(), CV_8U, cv::Scalar(0));
    cv::drawContours(own, contours, static_cast<int>(i), cv::Scalar(255), cv::FILLED, cv::LINE_8,
                     cv::noArray(), 0, cv::Point(-r.x, -r.y));
    cv::bitwise_and(own, mask(r), own);
    // Mean colour membership: pixels the closing added (outside the colour range) count 0; in
    // range, sqrt(hue membership * max(saturation membership, 0.5)).
    int area = 0;
    double membership = 0.0;
    std::vector<float> depths;
    for (int y = 0; y < r.height; ++y) {
      const std::uint8_t* o = own.ptr<std::uint8_t>(y);
      const std::uint8_t* in = in_range.ptr<std::uint8_t>(r.y + y) + r.x;
      const cv::Vec3b* p = hsv.ptr<cv::Vec3b>(r.y + y) + r.x;
      for (int x = 0; x < r.width; ++x) {
        if (o[x] == 0) continue;
        ++area;
        if (c.depth_gating && !frame.depth.empty()) {
          const float z = frame.depth.at(r.x + x, r.y + y);
          if (z > 0.0f) depths.push_back(z);
        }
        if (in[x] == 0) continue;
        membership += ColourMembership(p[x][0], p[x][1], p[x][2], c);
      }
    }
    if (area < c.min_area_px || area > max_area) continue;
    const double fill = static_cast<double>(area) / r.area();
    const double score = std::clamp(membership / area * fill, 0.0, 1.0);
    if (score < c.min_score) continue;
    if (c.depth_gating && !frame.depth.empty()) {
      if (depths.empty()) continue;
      std::nth_element(depths.begin(),
                       depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2),
                       depths.end());
      const double median = depths[depths.size() / 2];
      if (median < c.min_depth || median > c.max_depth) continue;
    }
    Detection det;
    det.box = Box{static_cast<double>(r.x), static_cast<double>(r.y),
                  static_cast<double>(r.x + r.width), static_cast<double>(r.y + r.height)};
    det.score = score;
    det.class_id = c.class_id;
    out.push_back(det);
  }
  std::sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) {
    return a.box.x0 < b.box.x0 || (a.box.x0 == b.box.x0 && a.box.y0 < b.box.y0);
  });
  return out;
}

}  // namespace silbench::perception
