#include "silbench/perception/picking/picking_point.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "silbench/core/config_error.h"
#include "silbench/core/errors.h"

namespace silbench::perception {
namespace {

cv::Mat Wrap(const ImageRgb8& im) {
  return cv::Mat(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data.data()));
}

// Two centres on the S histogram: its highest peak and the highest bin at least `separation`
// bins from it (after smoothing), in ascending order.
std::vector<double> Histogram(const cv::Mat& s) {
  std::vector<double> hist(256, 0.0);
  for (int y = 0; y < s.rows; ++y) {
    const std::uint8_t* row = s.ptr<std::uint8_t>(y);
    for (int x = 0; x < s.cols; ++x) hist[row[x]] += 1.0;
  }
  return hist;
}

std::pair<double, double> TwoPeaks(const std::vector<double>& hist, int smoothing, int separation) {
  std::vector<double> smooth(256, 0.0);
  const int h = std::max(0, smoothing / 2);
  for (int i = 0; i < 256; ++i) {
    for (int j = std::max(0, i - h); j <= std::min(255, i + h); ++j) smooth[i] += hist[j];
  }
  const int p1 = static_cast<int>(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
  int p2 = -1;
  for (int i = 0; i < 256; ++i) {
    if (std::abs(i - p1) < separation) continue;
    if (p2 < 0 || smooth[i] > smooth[p2]) p2 = i;
  }
  if (p2 < 0) p2 = p1 < 128 ? 255 : 0;
  return {std::min(p1, p2), std::max(p1, p2)};
}

// Copies the segmentation's box and centroid into the result; false (with the failure) when
// there is no cluster.
bool StartFrom(const ClusterSegmentation& seg, PickingResult* r) {
  if (!seg.found) {
    r->failure = "no fruit region";
    return false;
  }
  r->has_cluster = true;
  r->cluster_box = seg.box;
  r->centroid = seg.centroid;
  return true;
}

}  // namespace

namespace {

// Fills holes: what the border cannot reach through the background is inside the regions.
cv::Mat FillHoles(const cv::Mat& regions) {
  cv::Mat outside = regions.clone();
  cv::copyMakeBorder(outside, outside, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::floodFill(outside, cv::Point(0, 0), 128);
  const cv::Mat inner = outside(cv::Rect(1, 1, regions.cols, regions.rows)) != 128;
  return regions | inner;
}

Image<std::uint8_t> ToImage(const cv::Mat& m) {
  Image<std::uint8_t> im(m.cols, m.rows, 1);
  for (int y = 0; y < m.rows; ++y)
    std::memcpy(&im.data[static_cast<std::size_t>(y) * m.cols], m.ptr(y),
                static_cast<std::size_t>(m.cols));
  return im;
}

// The stem ROI above the rectangle, centred on the centroid (clipped to the image).
cv::Rect StemRoi(const ClusterSegmentation& seg, const KmeansHarrisConfig& c, int width,
                 int height) {
  const int rw = std::max(1, static_cast<int>(std::lround(c.roi_width * seg.box.width)));
  const int rh = std::max(1, static_cast<int>(std::lround(c.roi_height * seg.box.height)));
  cv::Rect roi(static_cast<int>(std::lround(seg.centroid.x() - 0.5 * rw)), seg.box.y - rh, rw, rh);
  roi &= cv::Rect(0, 0, width, height);
  return roi;
}

// The stem is darker than what is behind it.
cv::Mat StemMask(const cv::Mat& grey, const KmeansHarrisConfig& c) {
  cv::Mat stem;
  if (c.stem_threshold < 0) {
    cv::threshold(grey, stem, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
  } else {
    cv::threshold(grey, stem, c.stem_threshold, 255, cv::THRESH_BINARY_INV);
  }
  return stem;
}

// Circle-distance function: stem pixels within R of each corner; the index of the corner with
// the most (the first of equals). Every corner joins r->corners in image pixels.
int BestCorner(const std::vector<cv::Point2f>& corners, const cv::Mat& stem, double circle_radius,
               const cv::Rect& roi, PickingResult* r) {
  const int rad = static_cast<int>(std::ceil(circle_radius));
  int best = -1, best_count = -1;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const cv::Point2f& p = corners[i];
    r->corners.emplace_back(p.x + roi.x, p.y + roi.y);
    int count = 0;
    for (int y = std::max(0, static_cast<int>(p.y) - rad);
         y <= std::min(stem.rows - 1, static_cast<int>(p.y) + rad); ++y) {
      const std::uint8_t* row = stem.ptr<std::uint8_t>(y);
      for (int x = std::max(0, static_cast<int>(p.x) - rad);
           x <= std::min(stem.cols - 1, static_cast<int>(p.x) + rad); ++x) {
        const double dx = x - p.x, dy = y - p.y;
        if (row[x] && dx * dx + dy * dy <= circle_radius * circle_radius) ++count;
      }
    }
    if (count > best_count) {
      best_count = count;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// The longest of `lines` above the corner `a` and at least `min_length` long, into *line; its
// length, or -1 when there is none.
double LongestLineAbove(const std::vector<cv::Vec4i>& lines, const cv::Point2f& a,
                        double min_length, cv::Vec4i* line) {
  double longest = -1.0;
  for (cv::Vec4i l : lines) {
    // The part of the line above the corner (a line that runs past it is cut there).
    if (l[1] >= a.y && l[3] >= a.y) continue;
    if (l[1] >= a.y || l[3] >= a.y) {
      if (l[1] >= a.y) l = cv::Vec4i(l[2], l[3], l[0], l[1]);  // (x0, y0) above
      const double cut = std::floor(a.y) - 1.0;
      const double t = (cut - l[1]) / static_cast<double>(l[3] - l[1]);
      l[2] = static_cast<int>(std::lround(l[0] + t * (l[2] - l[0])));
      l[3] = static_cast<int>(cut);
    }
    const double len = std::hypot(l[2] - l[0], l[3] - l[1]);
    if (len >= min_length && len > longest) {
      longest = len;
      *line = l;
    }
  }
  return longest;
}

// Intersections of the line through `start` (direction `dir`) with the stem's edges; the one
// with the smallest y into *top. false when the line meets none.
bool TopEdgeOnLine(const cv::Mat& edges, const Eigen::Vector2d& start, const Eigen::Vector2d& dir,
                   Eigen::Vector2d* top) {
  bool hit = false;
  for (double t = 0.0;; t += 0.5) {
    const Eigen::Vector2d p = start + t * dir;
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    if (x < 0 || y < 0 || x >= edges.cols || y >= edges.rows) break;
    if (edges.at<std::uint8_t>(y, x) && (!hit || p.y() < top->y())) {
      *top = p;
      hit = true;
    }
  }
  return hit;
}

}  // namespace

Image<std::uint8_t> ColourFruitRegions(const ImageRgb8& rgb,
                                       const ClassicalDetectorConfig& colour) {
  const Image<std::uint8_t> in = ColourMask(rgb, colour);
  cv::Mat m(in.height, in.width, CV_8UC1, const_cast<std::uint8_t*>(in.data.data()));
  cv::Mat closed;
  cv::morphologyEx(m, closed, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  return ToImage(FillHoles(closed));
}

ClusterSegmentation SegmentCluster(const ImageRgb8& rgb, const KmeansHarrisConfig& c) {
  ClusterSegmentation seg;
  cv::Mat hsv;
  cv::cvtColor(Wrap(rgb), hsv, cv::COLOR_RGB2HSV);
  cv::Mat s;
  cv::extractChannel(hsv, s, 1);
  // K-means, two clusters on S, started at the two histogram peaks (fewer iterations, §2).
  // On the histogram: the class sums are integers, the same as summed pixel by pixel.
  const std::vector<double> hist = Histogram(s);
  auto [c0, c1] = TwoPeaks(hist, c.histogram_smoothing, c.peak_separation);
  for (int it = 0; it < c.kmeans_iterations; ++it) {
    const double t = 0.5 * (c0 + c1);
    double sum0 = 0, sum1 = 0, n0 = 0, n1 = 0;
    for (int v = 0; v < 256; ++v) {
      if (v < t) {
        sum0 += v * hist[v];
        n0 += hist[v];
      } else {
        sum1 += v * hist[v];
        n1 += hist[v];
      }
    }
    const double m0 = n0 > 0 ? sum0 / n0 : c0, m1 = n1 > 0 ? sum1 / n1 : c1;
    const bool done = std::abs(m0 - c0) < c.kmeans_epsilon && std::abs(m1 - c1) < c.kmeans_epsilon;
    c0 = m0;
    c1 = m1;
    if (done) break;
  }
  cv::Mat fruit;
  cv::threshold(s, fruit, 0.5 * (c0 + c1), 255, cv::THRESH_BINARY);  // the saturated class
  // Area threshold: drop small regions.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(fruit, labels, stats, centroids, 8, CV_32S);
  int best = -1;
  std::vector<std::uint8_t> kept(static_cast<std::size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < c.min_region_area) continue;
    kept[static_cast<std::size_t>(i)] = 255;
    if (best < 0 || area > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  }
  if (best < 0) return seg;
  cv::Mat region = FillHoles(labels == best);
  cv::Mat all(labels.size(), CV_8UC1);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      all.at<std::uint8_t>(y, x) = kept[static_cast<std::size_t>(labels.at<int>(y, x))];
  seg.fruit_regions = ToImage(FillHoles(all));
  const cv::Rect box = cv::boundingRect(region);
  const cv::Moments m = cv::moments(region, true);
  seg.found = m.m00 > 0;
  seg.box = {box.x, box.y, box.width, box.height};
  seg.centroid = Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);
  seg.mask = ToImage(region);
  return seg;
}

KmeansHarrisConfig KmeansHarrisConfig::Scaled(double scale) const {
  KmeansHarrisConfig c = *this;
  c.min_region_area = min_region_area * scale * scale;
  c.min_corner_distance = min_corner_distance * scale;
  c.circle_radius = std::max(1.0, circle_radius * scale);
  c.hough_threshold = std::max(1, static_cast<int>(std::lround(hough_threshold * scale)));
  c.hough_min_length = hough_min_length * scale;
  c.hough_max_gap = hough_max_gap * scale;
  return c;
}

void KmeansHarrisConfig::Validate() const {
  using check::InRange;
  using check::Positive;
  InRange("histogram_smoothing", histogram_smoothing, 1, 64);
  InRange("peak_separation", peak_separation, 1, 200);
  InRange("kmeans_iterations", kmeans_iterations, 1, 1000);
  Positive("kmeans_epsilon", kmeans_epsilon, 100.0);
  InRange("min_region_area", min_region_area, 0.0, 1e8);
  Positive("roi_width", roi_width, 5.0);
  Positive("roi_height", roi_height, 5.0);
  InRange("harris_block", harris_block, 2, 31);
  if (harris_aperture != 1 && harris_aperture != 3 && harris_aperture != 5 &&
      harris_aperture != 7) {
    throw ConfigError("harris_aperture", "must be 1, 3, 5 or 7");
  }
  InRange("harris_k", harris_k, 0.0, 0.25);
  Positive("harris_quality", harris_quality, 1.0);
  InRange("max_corners", max_corners, 1, 10000);
  InRange("min_corner_distance", min_corner_distance, 0.0, 1000.0);
  Positive("circle_radius", circle_radius, 1000.0);
  InRange("stem_threshold", stem_threshold, -1, 255);
  Positive("hough_rho", hough_rho, 100.0);
  Positive("hough_theta_deg", hough_theta_deg, 90.0);
  InRange("hough_threshold", hough_threshold, 1, 100000);
  InRange("hough_min_length", hough_min_length, 0.0, 10000.0);
  InRange("hough_max_gap", hough_max_gap, 0.0, 10000.0);
  InRange("canny_low", canny_low, 0.0, 1000.0);
  InRange("canny_high", canny_high, canny_low, 1000.0);
}

KmeansHarrisPicker::KmeansHarrisPicker(const KmeansHarrisConfig& config)
    : config_(RequireValid(config, "KmeansHarrisConfig")) {}

PickingResult KmeansHarrisPicker::Find(const ImageRgb8& rgb) const {
  return Find(rgb, SegmentCluster(rgb, config_));
}

PickingResult KmeansHarrisPicker::Find(const ImageRgb8& rgb, const ClusterSegmentation& seg) const {
  const KmeansHarrisConfig& c = config_;
  PickingResult r;
  if (!StartFrom(seg, &r)) return r;
  const cv::Rect roi = StemRoi(seg, c, rgb.width, rgb.height);
  r.roi = {roi.x, roi.y, roi.width, roi.height};
  if (roi.width < 3 || roi.height < 3) {
    r.failure = "stem ROI outside the image";
    return r;
  }
  cv::Mat grey;
  cv::cvtColor(Wrap(rgb)(roi), grey, cv::COLOR_RGB2GRAY);
  const cv::Mat stem = StemMask(grey, c);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(grey, corners, c.max_corners, c.harris_quality, c.min_corner_distance,
                          cv::noArray(), c.harris_block, c.harris_aperture, true, c.harris_k);
  if (corners.empty()) {
    r.failure = "no Harris corner in the stem ROI";
    return r;
  }
  const int best = BestCorner(corners, stem, c.circle_radius, roi, &r);
  const cv::Point2f a = corners[static_cast<std::size_t>(best)];
  r.corner = Eigen::Vector2d(a.x + roi.x, a.y + roi.y);
  // Hough lines of the stem's edges, above the corner; the longest gives the slope.
  cv::Mat edges;
  cv::Canny(stem, edges, c.canny_low, c.canny_high);
  std::vector<cv::Vec4i> lines;
  cv::HoughLinesP(edges, lines, c.hough_rho, c.hough_theta_deg * CV_PI / 180.0, c.hough_threshold,
                  c.hough_min_length, c.hough_max_gap);
  cv::Vec4i line;
  const double longest = LongestLineAbove(lines, a, c.hough_min_length, &line);
  if (longest < 0) {
    r.failure = "no Hough line above the corner";
    return r;
  }
  r.hough_line =
      Eigen::Vector4d(line[0] + roi.x, line[1] + roi.y, line[2] + roi.x, line[3] + roi.y);
  Eigen::Vector2d dir(line[2] - line[0], line[3] - line[1]);
  dir.normalize();
  r.slope = std::abs(dir.x()) > 1e-12 ? dir.y() / dir.x() : INFINITY;
  if (dir.y() > 0) dir = -dir;  // walk upwards from the corner
  Eigen::Vector2d top(0, 0);
  if (!TopEdgeOnLine(edges, Eigen::Vector2d(a.x, a.y), dir, &top)) {
    r.failure = "the line through the corner meets no stem edge";
    return r;
  }
  r.found = true;
  r.point = Eigen::Vector2d(top.x() + roi.x, top.y() + roi.y);
  return r;
}

MidlinePicker::MidlinePicker(const KmeansHarrisConfig& segmentation, double height_fraction)
    : segmentation_(RequireValid(segmentation, "KmeansHarrisConfig")),
      height_fraction_(height_fraction) {
  // PickingConfig::Validate holds midline_height, where the fraction comes from, to [0, 3].
  SILBENCH_THROW_UNLESS(height_fraction >= 0.0 && height_fraction <= 3.0,
                        "height_fraction " + check::Number(height_fraction) + ", not in [0, 3]");
}

PickingResult MidlinePicker::Find(const ImageRgb8& rgb) const {
  return Find(SegmentCluster(rgb, segmentation_));
}

PickingResult MidlinePicker::Find(const ClusterSegmentation& seg) const {
  PickingResult r;
  if (!StartFrom(seg, &r)) return r;
  r.found = true;
  r.point = Eigen::Vector2d(seg.box.x + 0.5 * seg.box.width,
                            seg.box.y - height_fraction_ * seg.box.height);
  return r;
}

}  // namespace silbench::perception
