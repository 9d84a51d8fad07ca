#include "silbench/perception/picking/fruit_instances.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "silbench/core/config_error.h"

namespace silbench::perception {
namespace {

// One maximum of the distance (a component of the peaks): its centre and depth in image
// pixels, and its first pixel's index in the image (the order of equals).
struct Seed {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0;
  int count = 0, first = 0;
};

// The seeds of the peaks' components 1..n-1 (`labels` and `dist` cover `roi` of an image
// `stride` pixels wide), deepest first, the first in the image first among equals.
std::vector<Seed> Seeds(const cv::Mat& labels, int n, const cv::Mat& dist, const cv::Rect& roi,
                        int stride) {
  const int ox = roi.x, oy = roi.y;
  const int w = roi.width, h = roi.height;
  std::vector<Seed> seeds(static_cast<std::size_t>(std::max(0, n - 1)));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int l = labels.at<int>(y, x);
      if (l == 0) continue;
      Seed& s = seeds[static_cast<std::size_t>(l - 1)];
      if (s.count == 0) s.first = (y + oy) * stride + x + ox;
      s.centre += Eigen::Vector2d(x + ox, y + oy);
      s.radius = std::max(s.radius, static_cast<double>(dist.at<float>(y, x)));
      ++s.count;
    }
  for (Seed& s : seeds) s.centre /= s.count;
  std::stable_sort(seeds.begin(), seeds.end(), [](const Seed& a, const Seed& b) {
    return a.radius > b.radius || (a.radius == b.radius && a.first < b.first);
  });
  return seeds;
}

// The shallowest point of the region on the segment between two maxima (`dist` covers `roi`).
double Saddle(const cv::Mat& dist, const cv::Rect& roi, const Eigen::Vector2d& a,
              const Eigen::Vector2d& b) {
  const int ox = roi.x, oy = roi.y;
  const int w = roi.width, h = roi.height;
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm())));
  float lowest = 1e30f;
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / steps);
    const int x = std::clamp(static_cast<int>(std::lround(p.x())) - ox, 0, w - 1);
    const int y = std::clamp(static_cast<int>(std::lround(p.y())) - oy, 0, h - 1);
    lowest = std::min(lowest, dist.at<float>(y, x));
  }
  return static_cast<double>(lowest);
}

// Maxima of one fruit (plateau pieces, a ridge broken by a notch) are within the separation
// or joined by a saddle nearly as deep as the shallower of them; two fruits meet at a narrow
// waist (the chord where their outlines cross). The deepest maximum stands for the fruit.
std::vector<Seed> MergeSeeds(const std::vector<Seed>& seeds, const cv::Mat& dist,
                             const cv::Rect& roi, const FruitSplitConfig& c) {
  std::vector<Seed> kept;
  for (const Seed& s : seeds) {
    bool same = false;
    for (const Seed& k : kept) {
      same |=
          (k.centre - s.centre).norm() < c.min_separation_px ||
          Saddle(dist, roi, k.centre, s.centre) >= c.merge_saddle * std::min(k.radius, s.radius);
    }
    if (!same && static_cast<int>(kept.size()) < c.max_fruits) kept.push_back(s);
  }
  return kept;
}

// Each region pixel (`binary` covers `roi` of a width x height image) goes to the fruit it lies
// deepest in (radius less distance to the centre; the first of equals): out[k]'s pixels and box.
void AssignPixels(const cv::Mat& binary, const cv::Rect& roi, int width, int height,
                  const std::vector<Seed>& kept, std::vector<FruitInstance>* out) {
  const int ox = roi.x, oy = roi.y, stride = width;
  const int w = roi.width, h = roi.height;
  std::vector<int> x0(kept.size(), width), y0(kept.size(), height), x1(kept.size(), -1),
      y1(kept.size(), -1);
  for (int y = oy; y < oy + h; ++y)
    for (int x = ox; x < ox + w; ++x) {
      if (!binary.at<std::uint8_t>(y - oy, x - ox)) continue;
      std::size_t best = 0;
      double depth = -1e300;
      for (std::size_t k = 0; k < kept.size(); ++k) {
        const double d = kept[k].radius - (Eigen::Vector2d(x, y) - kept[k].centre).norm();
        if (d > depth) {
          depth = d;
          best = k;
        }
      }
      (*out)[best].pixels.push_back(y * stride + x);
      x0[best] = std::min(x0[best], x);
      y0[best] = std::min(y0[best], y);
      x1[best] = std::max(x1[best], x);
      y1[best] = std::max(y1[best], y);
    }
  for (std::size_t k = 0; k < out->size(); ++k) {
    (*out)[k].box = {x0[k], y0[k], x1[k] - x0[k] + 1, y1[k] - y0[k] + 1};
  }
}

}  // namespace

FruitSplitConfig FruitSplitConfig::Scaled(double scale) const {
  FruitSplitConfig out = *this;
  out.min_radius_px *= scale;
  out.min_separation_px *= scale;
  return out;
}

void FruitSplitConfig::Validate() const {
  check::InRange("min_radius_px", min_radius_px, 0.5, 1000.0);
  check::InRange("min_separation_px", min_separation_px, 1.0, 1000.0);
  check::InRange("merge_saddle", merge_saddle, 0.0, 1.0);
  check::InRange("max_fruits", max_fruits, 1, 1000);
  check::InRange("max_hue_deg", max_hue_deg, 0.0, 180.0);
}

std::vector<FruitInstance> SplitFruits(const Image<std::uint8_t>& region,
                                       const FruitSplitConfig& c) {
  std::vector<FruitInstance> out;
  if (region.width == 0 || region.height == 0) return out;
  const cv::Mat full(region.height, region.width, CV_8UC1,
                     const_cast<std::uint8_t*>(region.data.data()));
  const cv::Rect bounds = cv::boundingRect(full);
  if (bounds.area() == 0) return out;
  // The work stays in the region's box and a margin of background wider than the maxima's disc:
  // every distance, maximum and label is the one of the whole image (the nearest background
  // pixel of an inside pixel is never beyond the margin's ring), at a fraction of the cost.
  const int r = static_cast<int>(std::ceil(c.min_separation_px));
  const cv::Rect roi = (bounds + cv::Size(2 * r + 4, 2 * r + 4) - cv::Point(r + 2, r + 2)) &
                       cv::Rect(0, 0, region.width, region.height);
  cv::Mat binary = full(roi) != 0;
  cv::Mat dist;
  cv::distanceTransform(binary, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  // Local maxima over a disc of the separation's radius; a plateau's pixels form one component.
  cv::Mat dilated;
  cv::dilate(dist, dilated,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  cv::Mat peaks = (dist >= dilated) & (dist >= c.min_radius_px);
  cv::Mat labels;
  const int n = cv::connectedComponents(peaks, labels, 8, CV_32S);
  const std::vector<Seed> kept =
      MergeSeeds(Seeds(labels, n, dist, roi, region.width), dist, roi, c);
  out.resize(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    out[k].centre = kept[k].centre;
    out[k].radius_px = kept[k].radius;
  }
  if (kept.empty()) return out;
  AssignPixels(binary, roi, region.width, region.height, kept, &out);
  return out;
}

bool IsRedFruit(const ImageRgb8& rgb, const FruitInstance& fruit, double max_hue_deg) {
  std::vector<double> off;
  off.reserve(fruit.pixels.size());
  for (const int i : fruit.pixels) {
    const std::size_t at = static_cast<std::size_t>(i) * 3;
    if (at + 2 >= rgb.data.size()) continue;
    const double r = rgb.data[at], g = rgb.data[at + 1], b = rgb.data[at + 2];
    const double hi = std::max({r, g, b}), lo = std::min({r, g, b});
    if (hi - lo <= 0.0) {
      off.push_back(180.0);  // grey: no hue, as far from red as can be
      continue;
    }
    double hue = 0.0;  // degrees, 0 = red
    if (hi == r)
      hue = 60.0 * (g - b) / (hi - lo);
    else if (hi == g)
      hue = 60.0 * (2.0 + (b - r) / (hi - lo));
    else
      hue = 60.0 * (4.0 + (r - g) / (hi - lo));
    hue = std::fmod(hue + 360.0, 360.0);
    off.push_back(std::min(hue, 360.0 - hue));
  }
  if (off.empty()) return false;
  const auto mid = off.begin() + static_cast<long>(off.size() / 2);
  std::nth_element(off.begin(), mid, off.end());
  return *mid <= max_hue_deg;
}

FruitCentre LocateFruit(const Image<float>& depth, const FruitInstance& fruit,
                        const CameraIntrinsics& k, double radius_offset, double window_fraction) {
  FruitCentre out;
  const double reach = window_fraction * fruit.radius_px;
  std::vector<float> near, all;
  for (const int i : fruit.pixels) {
    const int x = i % depth.width, y = i / depth.width;
    if (y >= depth.height) continue;
    const float z = depth.at(x, y);
    if (!(z > 0.0f)) continue;
    all.push_back(z);
    if ((Eigen::Vector2d(x, y) - fruit.centre).norm() <= reach) near.push_back(z);
  }
  std::vector<float>& zs = near.empty() ? all : near;
  if (zs.empty()) return out;
  const auto mid = zs.begin() + static_cast<long>(zs.size() / 2);
  std::nth_element(zs.begin(), mid, zs.end());
  const double z = *mid + radius_offset;
  out.valid = true;
  out.support = static_cast<int>(zs.size());
  out.camera = {(fruit.centre.x() - k.cx) * z / k.fx, (fruit.centre.y() - k.cy) * z / k.fy, z};
  return out;
}

std::vector<FruitInstance> RedFruits(const ImageRgb8& rgb, const Image<std::uint8_t>& region,
                                     const FruitSplitConfig& split) {
  std::vector<FruitInstance> found;
  for (FruitInstance& k : SplitFruits(region, split)) {
    if (IsRedFruit(rgb, k, split.max_hue_deg)) found.push_back(std::move(k));
  }
  return found;
}

}  // namespace silbench::perception
