// The constant-velocity Kalman filter of ByteTrack (from DeepSORT): state
// (x, y, a, h, vx, vy, va, vh) with box centre (x, y), aspect a = w / h and height h, measurement
// (x, y, a, h). Noise scales with the box height (std weights 1/20 for position, 1/160 for
// velocity, per frame). dt is in frames, so dropped frames predict further.
#pragma once

#include <Eigen/Core>

namespace silbench::perception {

struct KalmanBoxState {
  Eigen::Matrix<double, 8, 1> mean = Eigen::Matrix<double, 8, 1>::Zero();
  Eigen::Matrix<double, 8, 8> covariance = Eigen::Matrix<double, 8, 8>::Identity();
};

class KalmanBoxFilter {
 public:
  static constexpr double kStdWeightPosition = 1.0 / 20.0;
  static constexpr double kStdWeightVelocity = 1.0 / 160.0;

  // measurement = (x, y, a, h)
  static KalmanBoxState Initiate(const Eigen::Vector4d& measurement);
  // dt in frames. Neither call checks its input (a zero height zeroes the position noise).
  static void Predict(KalmanBoxState* state, double dt = 1.0);
  static void Update(KalmanBoxState* state, const Eigen::Vector4d& measurement);
};

}  // namespace silbench::perception
