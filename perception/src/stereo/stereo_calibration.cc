#include "silbench/perception/stereo/stereo_calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "cv_image.h"
#include "silbench/core/config_error.h"

namespace silbench::perception {
namespace {

// The sector-based detector (findChessboardCornersSB), which unlike the classic detector does not
// stall for minutes on a large image with a small board, on a half-size image when the image is
// large (four times faster); the corners are then refined on the full image (cornerSubPix).
bool FindCorners(const cv::Mat& gray, const cv::Size& pattern, std::vector<cv::Point2f>* out) {
  const bool halve = gray.cols > 1000;
  cv::Mat small;
  if (halve) cv::resize(gray, small, cv::Size(gray.cols / 2, gray.rows / 2), 0, 0, cv::INTER_AREA);
  if (!cv::findChessboardCornersSB(halve ? small : gray, pattern, *out, cv::CALIB_CB_EXHAUSTIVE)) {
    return false;
  }
  if (halve) {
    for (cv::Point2f& p : *out) p = (p + cv::Point2f(0.5f, 0.5f)) * 2.0f - cv::Point2f(0.5f, 0.5f);
  }
  cv::cornerSubPix(gray, *out, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  return true;
}

CameraIntrinsics ToIntrinsics(const cv::Mat& K, const cv::Mat& D, const cv::Size& size) {
  CameraIntrinsics k;
  k.width = size.width;
  k.height = size.height;
  k.fx = K.at<double>(0, 0);
  k.fy = K.at<double>(1, 1);
  k.cx = K.at<double>(0, 2);
  k.cy = K.at<double>(1, 2);
  for (int i = 0; i < 5 && i < D.cols * D.rows; ++i) {
    k.distortion[static_cast<std::size_t>(i)] = D.at<double>(i);
  }
  return k;
}

template <int R, int C>
Eigen::Matrix<double, R, C> ToEigen(const cv::Mat& m) {
  Eigen::Matrix<double, R, C> e;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) e(r, c) = m.at<double>(r, c);
  return e;
}

}  // namespace

void CheckerboardConfig::Validate() const {
  check::InRange("inner_cols", inner_cols, 3, 50);
  check::InRange("inner_rows", inner_rows, 3, 50);
  if (inner_cols % 2 == inner_rows % 2) {
    throw ConfigError("inner_rows",
                      "one of inner_cols and inner_rows must be odd and the other "
                      "even (the board's orientation is ambiguous otherwise)");
  }
  check::InRange("square_m", square_m, 0.002, 1.0);
}

StereoCalibration CalibrateStereo(const CheckerboardConfig& board,
                                  const std::vector<std::pair<ImageRgb8, ImageRgb8>>& views) {
  StereoCalibration out;
  out.views = static_cast<int>(views.size());
  if (views.empty()) throw std::runtime_error("stereo calibration: no views");
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  const cv::Size size(views[0].first.width, views[0].first.height);
  std::vector<cv::Point3f> grid;
  for (int j = 0; j < board.inner_rows; ++j)
    for (int i = 0; i < board.inner_cols; ++i)
      grid.emplace_back(static_cast<float>(i * board.square_m),
                        static_cast<float>(j * board.square_m), 0.0f);
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left_px, right_px;
  for (const auto& [l, r] : views) {
    std::vector<cv::Point2f> a, b;
    if (!FindCorners(GreyOf(l), pattern, &a) || !FindCorners(GreyOf(r), pattern, &b)) continue;
    object.push_back(grid);
    left_px.push_back(std::move(a));
    right_px.push_back(std::move(b));
  }
  out.views_used = static_cast<int>(object.size());
  if (out.views_used < 3) {
    throw std::runtime_error("stereo calibration: the board was found in both images of " +
                             std::to_string(out.views_used) + " of " + std::to_string(out.views) +
                             " views (at least 3 needed)");
  }
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  std::vector<cv::Mat> rv, tv;
  const int flags = cv::CALIB_FIX_K3;
  out.left_rms_px = cv::calibrateCamera(object, left_px, size, K1, D1, rv, tv, flags);
  out.right_rms_px = cv::calibrateCamera(object, right_px, size, K2, D2, rv, tv, flags);
  out.rms_px = cv::stereoCalibrate(
      object, left_px, right_px, K1, D1, K2, D2, size, R, T, E, F, cv::CALIB_FIX_INTRINSIC,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9));
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0);
  out.left = ToIntrinsics(K1, D1, size);
  out.right = ToIntrinsics(K2, D2, size);
  out.R_RL = ToEigen<3, 3>(R);
  out.t_RL = ToEigen<3, 1>(T);
  out.R1 = ToEigen<3, 3>(R1);
  out.R2 = ToEigen<3, 3>(R2);
  out.P1 = ToEigen<3, 4>(P1);
  out.P2 = ToEigen<3, 4>(P2);
  out.Q = ToEigen<4, 4>(Q);
  return out;
}

struct StereoRectifier::Maps {
  cv::Mat K1, D1, R1, P1;
  cv::Mat left1, left2, right1, right2;  // fixed-point remap tables
};

namespace {

cv::Mat Camera(const CameraIntrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}
cv::Mat Distortion(const CameraIntrinsics& k) {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(i) = k.distortion[static_cast<std::size_t>(i)];
  return d;
}
template <int R, int C>
cv::Mat ToCv(const Eigen::Matrix<double, R, C>& e) {
  cv::Mat m(R, C, CV_64F);
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) m.at<double>(r, c) = e(r, c);
  return m;
}

ImageRgb8 Remap(const ImageRgb8& in, const cv::Mat& m1, const cv::Mat& m2) {
  ImageRgb8 out(in.width, in.height, 3);
  const cv::Mat src(in.height, in.width, CV_8UC3, const_cast<std::uint8_t*>(in.data.data()));
  cv::Mat dst(out.height, out.width, CV_8UC3, out.data.data());
  cv::remap(src, dst, m1, m2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

}  // namespace

StereoRectifier::StereoRectifier(const StereoCalibration& c)
    : calibration_(c), maps_(std::make_unique<Maps>()) {
  const cv::Size size(c.left.width, c.left.height);
  Maps& m = *maps_;
  m.K1 = Camera(c.left);
  m.D1 = Distortion(c.left);
  m.R1 = ToCv(c.R1);
  m.P1 = ToCv(c.P1);
  cv::initUndistortRectifyMap(m.K1, m.D1, m.R1, m.P1, size, CV_16SC2, m.left1, m.left2);
  cv::initUndistortRectifyMap(Camera(c.right), Distortion(c.right), ToCv(c.R2), ToCv(c.P2), size,
                              CV_16SC2, m.right1, m.right2);
}

StereoRectifier::~StereoRectifier() = default;

std::pair<ImageRgb8, ImageRgb8> StereoRectifier::Rectify(const ImageRgb8& left,
                                                         const ImageRgb8& right) const {
  return {Remap(left, maps_->left1, maps_->left2), Remap(right, maps_->right1, maps_->right2)};
}

Eigen::Vector2d StereoRectifier::ToRectified(const Eigen::Vector2d& left_px) const {
  const std::vector<cv::Point2d> in = {{left_px.x(), left_px.y()}};
  std::vector<cv::Point2d> out;
  cv::undistortPoints(in, out, maps_->K1, maps_->D1, maps_->R1, maps_->P1);
  return {out[0].x, out[0].y};
}

Eigen::Vector3d StereoRectifier::TriangulateLeft(const Eigen::Vector2d& px, double d) const {
  const Eigen::Vector4d h = calibration_.Q * Eigen::Vector4d(px.x(), px.y(), d, 1.0);
  const Eigen::Vector3d p_rect = h.head<3>() / h.w();
  return calibration_.R1.transpose() * p_rect;  // rectified left frame -> left camera frame
}

}  // namespace silbench::perception
