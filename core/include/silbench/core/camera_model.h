// Pinhole camera model with Brown-Conrady lens distortion, in the OpenCV convention: camera frame
// C has x right, y down, z forward; pixel (u, v) has its centre at integer coordinates, v = 0 is
// the top row. X_WC is the pose of the camera in the world (p_W = X_WC * p_C). Projection is
// OpenCV's projectPoints: x = X/Z, y = Y/Z, distorted by (k1, k2, p1, p2, k3), then K.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <optional>

namespace silbench {

// Intrinsics of a width x height image in pixels; a plain aggregate, not validated here.
struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0;  // px
  double fy = 0.0;  // px
  double cx = 0.0;  // px
  double cy = 0.0;  // px
  // Brown-Conrady distortion k1, k2, p1, p2, k3 (zeros: an ideal pinhole).
  std::array<double, 5> distortion{};

  bool HasDistortion() const {
    for (const double d : distortion) {
      if (d != 0.0) return true;
    }
    return false;
  }
};

// Normalised image point (X/Z, Y/Z) -> its distorted normalised point.
// d is (k1, k2, p1, p2, k3); checks nothing.
Eigen::Vector2d Distort(const std::array<double, 5>& d, const Eigen::Vector2d& x);
// The inverse of Distort, by fixed-point iteration as OpenCV's undistortPoints (converges for
// the moderate distortion of real lenses inside their field of view).
// Never throws: after 50 iterations without convergence it returns the last iterate.
Eigen::Vector2d Undistort(const std::array<double, 5>& d, const Eigen::Vector2d& x_distorted);

// Intrinsics plus the pose X_WC of the camera frame C (x right, y down, z forward) in world W.
struct CameraModel {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();

  // Projects a point given in the camera frame; nullopt when it lies at or behind z = min_z.
  std::optional<Eigen::Vector2d> ProjectCamera(const Eigen::Vector3d& p_C,
                                               double min_z = 1e-6) const {
    if (!(p_C.z() > min_z)) return std::nullopt;
    Eigen::Vector2d x(p_C.x() / p_C.z(), p_C.y() / p_C.z());
    if (intrinsics.HasDistortion()) x = Distort(intrinsics.distortion, x);
    return Eigen::Vector2d(intrinsics.fx * x.x() + intrinsics.cx,
                           intrinsics.fy * x.y() + intrinsics.cy);
  }
  // Projects a point p_W given in the world frame, through X_WC; nullopt as ProjectCamera.
  std::optional<Eigen::Vector2d> ProjectWorld(const Eigen::Vector3d& p_W,
                                              double min_z = 1e-6) const {
    return ProjectCamera(X_WC.inverse() * p_W, min_z);
  }
};

// Builds X_WC for a camera at p_WC looking at p_W_target with the world direction `up_W`
// pointing up in the image.
// Throws std::logic_error when up_W is parallel to the view direction (or p_W_target == p_WC).
Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_W_target,
                         const Eigen::Vector3d& up_W);

// Square-pixel intrinsics from a horizontal field of view, principal point at the image centre.
// That centre is ((width - 1) / 2, (height - 1) / 2). Checks nothing: hfov_deg in (0, 180).
CameraIntrinsics IntrinsicsFromHfov(int width, int height, double hfov_deg);

}  // namespace silbench
