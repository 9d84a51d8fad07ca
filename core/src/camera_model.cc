#include "silbench/core/camera_model.h"

#include <cmath>

#include "silbench/core/errors.h"
#include "silbench/core/units.h"

namespace silbench {

Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_W_target,
                         const Eigen::Vector3d& up_W) {
  const Eigen::Vector3d z_C = (p_W_target - p_WC).normalized();
  const Eigen::Vector3d x_raw = z_C.cross(up_W);
  SILBENCH_THROW_UNLESS(x_raw.norm() > 1e-9, "camera up vector is parallel to the view direction");
  const Eigen::Vector3d x_C = x_raw.normalized();
  const Eigen::Vector3d y_C = z_C.cross(x_C);
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = x_C;
  R_WC.col(1) = y_C;
  R_WC.col(2) = z_C;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = R_WC;
  X_WC.translation() = p_WC;
  return X_WC;
}

Eigen::Vector2d Distort(const std::array<double, 5>& d, const Eigen::Vector2d& x) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double xx = x.x(), yy = x.y();
  const double r2 = xx * xx + yy * yy;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {xx * radial + 2.0 * p1 * xx * yy + p2 * (r2 + 2.0 * xx * xx),
          yy * radial + p1 * (r2 + 2.0 * yy * yy) + 2.0 * p2 * xx * yy};
}

Eigen::Vector2d Undistort(const std::array<double, 5>& d, const Eigen::Vector2d& x_distorted) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  Eigen::Vector2d x = x_distorted;
  for (int i = 0; i < 50; ++i) {
    const double r2 = x.squaredNorm();
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const Eigen::Vector2d tangential(2.0 * p1 * x.x() * x.y() + p2 * (r2 + 2.0 * x.x() * x.x()),
                                     p1 * (r2 + 2.0 * x.y() * x.y()) + 2.0 * p2 * x.x() * x.y());
    const Eigen::Vector2d next = (x_distorted - tangential) / radial;
    const bool done = (next - x).squaredNorm() < 1e-24;
    x = next;
    if (done) break;
  }
  return x;
}

CameraIntrinsics IntrinsicsFromHfov(int width, int height, double hfov_deg) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * hfov_deg * kPi / 180.0);
  k.fy = k.fx;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

}  // namespace silbench
