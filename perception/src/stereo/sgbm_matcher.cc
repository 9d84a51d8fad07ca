#include "silbench/perception/stereo/sgbm_matcher.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "silbench/core/config_error.h"

namespace silbench::perception {
namespace {

cv::Mat Wrap(const ImageRgb8& im) {
  return cv::Mat(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data.data()));
}

}  // namespace

const char* SgbmModeName(SgbmMode mode) {
  switch (mode) {
    case SgbmMode::kSgbm3Way:
      return "sgbm_3way";
    case SgbmMode::kSgbm:
      return "sgbm";
    case SgbmMode::kHh:
      return "hh";
  }
  return "?";
}

void SgbmConfig::Validate() const {
  using check::InRange;
  InRange("min_disparity", min_disparity, 0, 4096);
  InRange("num_disparities", num_disparities, 16, 2048);
  if (num_disparities % 16 != 0) throw ConfigError("num_disparities", "must be a multiple of 16");
  InRange("block_size", block_size, 1, 31);
  if (block_size % 2 == 0) throw ConfigError("block_size", "must be odd");
  InRange("uniqueness_ratio", uniqueness_ratio, 0, 100);
  InRange("p1", p1, 0, 10000);
  // OpenCV keeps path costs in 16 bits: P2 = p2 * block^2 <= 32767.
  InRange("p2", p2, p1 + 1, 32767.0 / (block_size * block_size));
  InRange("disp12_max_diff", disp12_max_diff, -1, 4096);
  InRange("speckle_window", speckle_window, 0, 100000);
  InRange("speckle_range", speckle_range, 0, 1000);
  InRange("pre_filter_cap", pre_filter_cap, 1, 63);
}

void DisparitySamplingConfig::Validate() const {
  check::InRange("window", window, 0, 50);
  check::InRange("min_fraction", min_fraction, 0.0, 1.0);
  check::InRange("max_spread", max_spread, 0.0, 100.0);
}

float DisparityMap::At(int x, int y) const {
  const int u = x - x0, v = y - y0;
  if (u < 0 || v < 0 || u >= disparity.width || v >= disparity.height) return -1.0f;
  return disparity.at(u, v);
}

SgbmMatcher::SgbmMatcher(const SgbmConfig& config) : config_(RequireValid(config, "SgbmConfig")) {}

DisparityMap SgbmMatcher::Match(const ImageRgb8& left, const ImageRgb8& right, int x0, int y0,
                                int x1, int y1) const {
  if (left.width != right.width || left.height != right.height) {
    throw std::invalid_argument("stereo pair: images differ in size");
  }
  const SgbmConfig& c = config_;
  if (x1 == -1) x1 = left.width;
  if (y1 == -1) y1 = left.height;
  x0 = std::clamp(x0, 0, left.width);
  x1 = std::clamp(x1, x0, left.width);
  y0 = std::clamp(y0, 0, left.height);
  y1 = std::clamp(y1, y0, left.height);
  // OpenCV finds disparities for columns >= min + num - 1 of its input only: start the window
  // that far left of x0 (or at 0).
  const int reach = c.min_disparity + c.num_disparities;
  const int wx0 = std::max(0, x0 - reach);
  const cv::Rect roi(wx0, y0, x1 - wx0, y1 - y0);
  DisparityMap out;
  out.x0 = x0;
  out.y0 = y0;
  out.disparity = Image<float>(x1 - x0, y1 - y0, 1);
  std::fill(out.disparity.data.begin(), out.disparity.data.end(), -1.0f);
  // Nothing to match when no column of the window can see the whole disparity range (OpenCV
  // also misbehaves on windows narrower than the range).
  if (roi.height <= 0 || x1 <= x0 || roi.width <= reach + c.block_size / 2) return out;
  cv::Mat gl, gr;
  cv::cvtColor(Wrap(left)(roi), gl, cv::COLOR_RGB2GRAY);
  cv::cvtColor(Wrap(right)(roi), gr, cv::COLOR_RGB2GRAY);
  const int area = c.block_size * c.block_size;
  const int mode = c.mode == SgbmMode::kSgbm ? cv::StereoSGBM::MODE_SGBM
                   : c.mode == SgbmMode::kHh ? cv::StereoSGBM::MODE_HH
                                             : cv::StereoSGBM::MODE_SGBM_3WAY;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(
      c.min_disparity, c.num_disparities, c.block_size, c.p1 * area, c.p2 * area, c.disp12_max_diff,
      c.pre_filter_cap, c.uniqueness_ratio, c.speckle_window, c.speckle_range, mode);
  cv::Mat disp16;
  sgbm->compute(gl, gr, disp16);
  const int invalid = (c.min_disparity - 1) * 16;
  for (int y = 0; y < out.disparity.height; ++y) {
    const auto* row = disp16.ptr<std::int16_t>(y);
    for (int x = 0; x < out.disparity.width; ++x) {
      const int v = row[x + (x0 - wx0)];
      out.disparity.at(x, y) = v <= invalid ? -1.0f : static_cast<float>(v) / 16.0f;
    }
  }
  return out;
}

DisparitySample DisparityAt(const DisparityMap& map, const Eigen::Vector2d& px, int radius,
                            double min_fraction, double max_spread) {
  DisparitySample s;
  const int cx = static_cast<int>(std::lround(px.x())), cy = static_cast<int>(std::lround(px.y()));
  std::vector<double> values;
  for (int y = cy - radius; y <= cy + radius; ++y)
    for (int x = cx - radius; x <= cx + radius; ++x) {
      const float d = map.At(x, y);
      if (d > 0.0f) values.push_back(d);
    }
  s.support = static_cast<int>(values.size());
  const int window = (2 * radius + 1) * (2 * radius + 1);
  if (values.empty() || s.support < min_fraction * window) return s;
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  s.disparity = median(values);
  std::vector<double> dev;
  for (double v : values) dev.push_back(std::abs(v - s.disparity));
  s.valid = median(dev) <= max_spread;
  return s;
}

Eigen::Vector3d Triangulate(const CameraModel& left, double baseline, const Eigen::Vector2d& px,
                            double d) {
  const CameraIntrinsics& k = left.intrinsics;
  const double z = k.fx * baseline / d;
  const Eigen::Vector3d p_C((px.x() - k.cx) * z / k.fx, (px.y() - k.cy) * z / k.fy, z);
  return left.X_WC * p_C;
}

}  // namespace silbench::perception
