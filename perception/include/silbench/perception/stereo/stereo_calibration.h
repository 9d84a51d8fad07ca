// A lab's stereo calibration routine (Zhang's method, as OpenCV implements it): the inner corners
// of a checkerboard found in every view pair (findChessboardCorners + cornerSubPix), each camera
// calibrated on its views (calibrateCamera: K, k1 k2 p1 p2), then the pair (stereoCalibrate with
// those intrinsics: the right camera's pose), then rectified (stereoRectify). The estimate
// carries the errors a real calibration has (corner noise, a finite set of poses); the rig's
// matching and triangulation then use it instead of the ideal geometry.
#pragma once

#include <Eigen/Core>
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
  double square_m = 0.03;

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

}  // namespace silbench::perception
