#include "silbench/perception/picking/fruit_detector.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "silbench/core/config_error.h"
#include "silbench/core/units.h"

namespace silbench::perception {
namespace {
constexpr double kReach = 2.5;  // inscribed radii around a fruit's centre that are its pixels
}  // namespace

ClassicalDetectorConfig FruitDetectorConfig::DefaultRipe() {
  ClassicalDetectorConfig c;
  c.hue_min = 170.0;  // OpenCV hue, wrapping through 0
  c.hue_max = 12.0;
  c.sat_min = 130.0;  // fruit ~200; the wood and the ground ~85, noise reaching 90+
  c.sat_max = 255.0;
  c.val_min = 35.0;
  c.val_max = 255.0;
  c.min_area_px = 30.0;
  c.min_score = 0.05;
  c.class_id = kRipeFruit;
  return c;
}

ClassicalDetectorConfig FruitDetectorConfig::DefaultHalfMature() {
  ClassicalDetectorConfig c;
  c.hue_min = 14.0;
  c.hue_max = 32.0;
  c.sat_min = 120.0;
  c.sat_max = 255.0;
  c.val_min = 60.0;
  c.val_max = 255.0;
  c.min_area_px = 30.0;
  c.min_score = 0.05;
  c.class_id = kHalfMatureFruit;
  return c;
}

void FruitDetectorConfig::Validate() const {
  ValidateSection("ripe", ripe);
  if (half_mature_enabled) ValidateSection("half_mature", half_mature);
  split.Validate();
}

FruitDetector::FruitDetector(const FruitDetectorConfig& config)
    : config_(RequireValid(config, "FruitDetectorConfig")) {}

std::vector<Detection> FruitDetector::Detect(const SensorFrame& frame) const {
  const ImageRgb8& im = frame.rgb;
  if (im.empty() || im.channels != 3) throw std::invalid_argument("Detect needs an RGB frame");
  const cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data.data()));
  cv::Mat hsv;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  std::vector<Detection> out;
  const ClassicalDetectorConfig* classes[2] = {
      &config_.ripe, config_.half_mature_enabled ? &config_.half_mature : nullptr};
  for (int k = 0; k < 2; ++k) {
    if (!classes[k]) continue;
    const ClassicalDetectorConfig& c = *classes[k];
    std::vector<Detection> found;
    for (const FruitInstance& f : SplitFruits(ColourFruitRegions(im, c), config_.split)) {
      if (k == kRipeFruit && !IsRedFruit(im, f, config_.split.max_hue_deg)) continue;
      // The split hands every pixel of a region to some fruit, also those of a stalk or a
      // branch the colour range caught far from it: a fruit is what lies within kReach
      // inscribed radii of its centre (a half-hidden fruit's farthest pixel lies at ~2.2).
      const double reach2 = kReach * kReach * f.radius_px * f.radius_px;
      int x0 = im.width, y0 = im.height, x1 = -1, y1 = -1, area = 0, coloured = 0;
      for (const int i : f.pixels) {
        const int x = i % im.width, y = i / im.width;
        const double dx = x - f.centre.x(), dy = y - f.centre.y();
        if (dx * dx + dy * dy > reach2) continue;
        ++area;
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
        const cv::Vec3b& p = hsv.at<cv::Vec3b>(y, x);
        coloured += ColourMembership(p[0], p[1], p[2], c) > 0.0;
      }
      if (area < c.min_area_px || x1 < x0 || y1 < y0) continue;
      // The disc of the box's longer side: a fruit cut by a leaf or the border keeps its
      // diameter on one side, so the fraction is how much of it shows.
      const double side = std::max(x1 - x0 + 1, y1 - y0 + 1);
      const double disc = 0.25 * kPi * side * side;
      const double score =
          std::clamp(static_cast<double>(coloured) / area * std::min(1.0, area / disc), 0.0, 1.0);
      if (score < c.min_score) continue;
      Detection d;
      d.box = Box{static_cast<double>(x0), static_cast<double>(y0), static_cast<double>(x1 + 1),
                  static_cast<double>(y1 + 1)};
      d.score = score;
      d.class_id = k;
      found.push_back(d);
    }
    std::sort(found.begin(), found.end(), [](const Detection& a, const Detection& b) {
      const double ay = a.box.y0 + a.box.y1, by = b.box.y0 + b.box.y1;
      return ay < by || (ay == by && a.box.x0 + a.box.x1 < b.box.x0 + b.box.x1);
    });
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

}  // namespace silbench::perception
