// A lab's stereo calibration routine (Zhang's method, as OpenCV implements it): the inner corners
// of a checkerboard found in every view pair (findChessboardCornersSB, sub-pixel), each camera
// calibrated on its views (calibrateCamera: K, k1 k2 p1 p2), then the pair (stereoCalibrate with
// those intrinsics: the right camera's pose), then rectified (stereoRectify). The estimate
// carries the errors a real calibration has (corner noise, a finite set of poses); the rig's
// matching and triangulation then use it instead of the ideal geometry.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <utility>
#include <vector>

#include "silbench/core/camera_model.h"
#include "silbench/core/image.h"

namespace silbench::perception {

// The board: inner corners (cols x rows; one odd, one even keeps its orientation unambiguous)
// and the square's side. Keys: those of the litchi scene's `stereo.calibration`.
struct CheckerboardConfig {
  int inner_cols = 9;
  int inner_rows = 6;
  double square_m = 0.02;

  void Validate() const;  // ConfigError: inner_cols, inner_rows, square_m
};

struct StereoCalibration {
  int views = 0;        // view pairs offered
  int views_used = 0;   // pairs with the whole board found in both images
  double rms_px = 0.0;  // stereoCalibrate's RMS reprojection error over both cameras
  double left_rms_px = 0.0, right_rms_px = 0.0;  // each camera's own calibration
  CameraIntrinsics left, right;                  // estimated, distortion included
  // The right camera from the left: p_R = R_RL p_L + t_RL (OpenCV's R, T).
  Eigen::Matrix3d R_RL = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_RL = Eigen::Vector3d::Zero();
  // Rectification (stereoRectify, alpha 0): rotations into the rectified frames, their 3x4
  // projections, and Q, which maps (u, v, disparity, 1) of the rectified left image to 3D.
  Eigen::Matrix3d R1 = Eigen::Matrix3d::Identity(), R2 = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix<double, 3, 4> P2 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();

  double baseline_m() const { return t_RL.norm(); }
};

// Calibrates from view pairs (left, right) of the board. std::runtime_error when fewer than 3
// pairs show the whole board in both images.
StereoCalibration CalibrateStereo(const CheckerboardConfig& board,
                                  const std::vector<std::pair<ImageRgb8, ImageRgb8>>& views);

// Rectifies view pairs with a calibration (initUndistortRectifyMap + remap, bilinear), maps left
// image points into the rectified left image (undistortPoints with R1, P1) and triangulates a
// rectified point and its disparity (Q) back into the left camera's own frame (R1^T).
class StereoRectifier {
 public:
  explicit StereoRectifier(const StereoCalibration& calibration);
  ~StereoRectifier();
  StereoRectifier(const StereoRectifier&) = delete;
  StereoRectifier& operator=(const StereoRectifier&) = delete;

  // The images must be RGB of the calibration's size (not checked).
  std::pair<ImageRgb8, ImageRgb8> Rectify(const ImageRgb8& left, const ImageRgb8& right) const;
  Eigen::Vector2d ToRectified(const Eigen::Vector2d& left_px) const;
  // p_C of the left camera for rectified left pixel `px` and disparity `d` (> 0) in px.
  Eigen::Vector3d TriangulateLeft(const Eigen::Vector2d& px, double d) const;
  const StereoCalibration& calibration() const { return calibration_; }

 private:
  struct Maps;
  StereoCalibration calibration_;
  std::unique_ptr<Maps> maps_;
};

}  // namespace silbench::perception
