#include "silbench/perception/picking/contour_normals.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "silbench/core/config_error.h"
#include "silbench/core/units.h"

namespace silbench::perception {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double hi = v[h];
  if (v.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

// The normal of `n` (unit, image axes) as an angle from +x with y up, degrees in (-180, 180].
double AngleOf(const Eigen::Vector2d& n) { return std::atan2(-n.y(), n.x()) * 180.0 / kPi; }

// The outline of one fruit's pixels (its largest external contour), image coordinates.
std::vector<cv::Point> Outline(const FruitInstance& f, int width) {
  const PixelRect& b = f.box;
  cv::Mat mask(b.height + 2, b.width + 2, CV_8UC1, cv::Scalar(0));
  for (const int p : f.pixels) {
    const int x = p % width, y = p / width;
    mask.at<std::uint8_t>(y - b.y + 1, x - b.x + 1) = 255;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) return {};
  std::size_t best = 0;
  for (std::size_t i = 1; i < contours.size(); ++i)
    if (contours[i].size() > contours[best].size()) best = i;
  for (cv::Point& p : contours[best]) p += cv::Point(b.x - 1, b.y - 1);
  return contours[best];
}

// The disc a fruit cut by an occluder is completed to, or radius 0 when its box is whole.
struct Disc {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

// The cut side is the straight one: its edge row (or column) of pixels is the wider, where the
// intact side narrows to the fruit's round end.
Disc Completion(const FruitInstance& f, int width, double min_whr) {
  const PixelRect& b = f.box;
  const double w = b.width, h = b.height;
  int top = 0, bottom = 0, left = 0, right = 0;
  for (const int p : f.pixels) {
    const int x = p % width, y = p / width;
    top += y == b.y;
    bottom += y == b.y + b.height - 1;
    left += x == b.x;
    right += x == b.x + b.width - 1;
  }
  const Eigen::Vector2d mid(b.x + 0.5 * w, b.y + 0.5 * h);
  Disc d;
  if (h < min_whr * w) {  // the top or the bottom is missing
    d.radius = 0.5 * w;
    d.centre = Eigen::Vector2d(mid.x(), top >= bottom ? b.y + h - d.radius : b.y + d.radius);
  } else if (w < min_whr * h) {  // a side is missing
    d.radius = 0.5 * h;
    d.centre = Eigen::Vector2d(left >= right ? b.x + w - d.radius : b.x + d.radius, mid.y());
  }
  return d;
}

}  // namespace

void NormalsConfig::Validate() const {
  using check::InRange;
  InRange("contour_step_px", contour_step_px, 1, 100);
  InRange("min_angle_deg", min_angle_deg, 0.0, 90.0);
  InRange("max_angle_deg", max_angle_deg, 90.0, 180.0);
  InRange("min_whr", min_whr, 0.1, 1.0);
  InRange("line_height", line_height, 0.0, 3.0);
  InRange("alpha", alpha, 0.001, 0.5);
  InRange("min_normals", min_normals, 3, 5000);
}

NormalsConfig NormalsConfig::Scaled(double scale) const {
  NormalsConfig out = *this;
  out.contour_step_px = std::max(1, static_cast<int>(std::lround(contour_step_px * scale)));
  return out;
}

NormalsPickingResult NormalsPickingPoint(const std::vector<FruitInstance>& fruits, int width,
                                         const PixelRect& box, const NormalsConfig& c) {
  NormalsPickingResult r;
  r.line_y = box.y - c.line_height * box.height;
  auto add = [&](int fruit, const Eigen::Vector2d& start, const Eigen::Vector2d& n) {
    const double angle = AngleOf(n);
    if (!(angle > c.min_angle_deg && angle < c.max_angle_deg) || !(n.y() < 0.0)) return;
    ContourNormal k;
    k.fruit = fruit;
    k.start = start;
    k.direction = n;
    k.angle_deg = angle;
    k.projection_x = start.x() + (r.line_y - start.y()) * n.x() / n.y();
    r.normals.push_back(k);
  };
  for (std::size_t i = 0; i < fruits.size(); ++i) {
    const FruitInstance& f = fruits[i];
    const Disc disc = Completion(f, width, c.min_whr);
    if (disc.radius > 0.0) {
      ++r.completed;
      const double step = 1.0 / disc.radius;  // one per pixel of its outline
      for (double t = 0.0; t < 2.0 * kPi; t += step) {
        const Eigen::Vector2d n(std::cos(t), -std::sin(t));
        add(static_cast<int>(i), disc.centre + disc.radius * n, n);
      }
      continue;
    }
    const std::vector<cv::Point> outline = Outline(f, width);
    const int m = static_cast<int>(outline.size()), s = c.contour_step_px;
    if (m < 2 * s + 1) continue;
    // The chord's normal on the outside: by the outline's orientation (its signed area).
    const double turn = cv::contourArea(outline, true) > 0.0 ? 1.0 : -1.0;
    for (int j = 0; j < m; ++j) {  // every outline pixel: no sampling phase to bias the sides
      const cv::Point a = outline[static_cast<std::size_t>((j - s + m) % m)];
      const cv::Point b = outline[static_cast<std::size_t>((j + s) % m)];
      const Eigen::Vector2d p(outline[static_cast<std::size_t>(j)].x + 0.5,
                              outline[static_cast<std::size_t>(j)].y + 0.5);
      Eigen::Vector2d n = turn * Eigen::Vector2d(b.y - a.y, -(b.x - a.x));
      if (n.norm() == 0.0) continue;
      n.normalize();
      add(static_cast<int>(i), p, n);
    }
  }
  if (static_cast<int>(r.normals.size()) < c.min_normals) {
    r.failure = "normals: " + std::to_string(r.normals.size()) + " valid normals (< " +
                std::to_string(c.min_normals) + ")";
    return r;
  }
  // Per fruit (per box, as the paper extracts them), the median of its normals' projections.
  std::vector<std::vector<double>> per_fruit(fruits.size());
  int right = 0, left = 0;
  for (const ContourNormal& k : r.normals) {
    const int bin = std::clamp(static_cast<int>((k.angle_deg - c.min_angle_deg) /
                                                ((c.max_angle_deg - c.min_angle_deg) / 9.0)),
                               0, 8);
    ++r.histogram[static_cast<std::size_t>(bin)];
    per_fruit[static_cast<std::size_t>(k.fruit)].push_back(k.projection_x);
    ++(k.angle_deg < 90.0 ? right : left);
  }
  for (const std::vector<double>& p : per_fruit)
    if (!p.empty()) r.fruit_projections.push_back(Median(p));
  r.test = ShapiroWilkTest(r.fruit_projections);
  r.type = r.test.valid && r.test.p < c.alpha ? 'B' : 'A';
  // Type B: the stem is off the middle, towards the side most normals lean to.
  std::vector<double> side;
  for (const ContourNormal& k : r.normals)
    if ((k.angle_deg < 90.0) == (right >= left)) side.push_back(k.projection_x);
  const double x = r.type == 'A' ? Median(r.fruit_projections) : Median(side);
  r.point = Eigen::Vector2d(x, r.line_y);
  r.found = true;
  return r;
}

NormalsPicker::NormalsPicker(const KmeansHarrisConfig& segmentation, const FruitSplitConfig& split,
                             const NormalsConfig& normals, const OnnxSegmenter* instances)
    : segmentation_(RequireValid(segmentation, "KmeansHarrisConfig")),
      split_(RequireValid(split, "FruitSplitConfig")),
      normals_(RequireValid(normals, "NormalsConfig")),
      instances_(instances) {}

PickingResult NormalsPicker::Find(const ImageRgb8& rgb, NormalsPickingResult* details) const {
  return Find(rgb, SegmentCluster(rgb, segmentation_), details);
}

PickingResult NormalsPicker::Find(const ImageRgb8& rgb, const ClusterSegmentation& seg,
                                  NormalsPickingResult* details) const {
  PickingResult r;
  if (!seg.found) {
    r.failure = "segmentation: no fruit region";
    return r;
  }
  r.has_cluster = true;
  r.cluster_box = seg.box;
  r.centroid = seg.centroid;
  std::vector<FruitInstance> fruits;
  if (instances_) {
    const PixelRect& b = seg.box;
    for (SegmentedInstance& s : instances_->Segment(rgb)) {
      const Eigen::Vector2d& c = s.mask.centre;
      if (c.x() >= b.x && c.y() >= b.y && c.x() < b.x + b.width && c.y() < b.y + b.height)
        fruits.push_back(std::move(s.mask));
    }
  } else {
    fruits = SplitFruits(seg.mask, split_);
  }
  const NormalsPickingResult n = NormalsPickingPoint(fruits, rgb.width, seg.box, normals_);
  r.found = n.found;
  r.failure = n.failure;
  r.point = n.point;
  if (n.found) r.type = n.type;
  if (details) *details = n;
  return r;
}

}  // namespace silbench::perception
