#include "silbench/perception/kalman_box_filter.h"

#include <Eigen/Cholesky>

namespace silbench::perception {

using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat8 = Eigen::Matrix<double, 8, 8>;

KalmanBoxState KalmanBoxFilter::Initiate(const Eigen::Vector4d& z) {
  KalmanBoxState s;
  s.mean.head<4>() = z;
  s.mean.tail<4>().setZero();
  const double h = z[3];
  Vec8 std;
  std << 2 * kStdWeightPosition * h, 2 * kStdWeightPosition * h, 1e-2, 2 * kStdWeightPosition * h,
      10 * kStdWeightVelocity * h, 10 * kStdWeightVelocity * h, 1e-5, 10 * kStdWeightVelocity * h;
  s.covariance = std.cwiseProduct(std).asDiagonal();
  return s;
}

void KalmanBoxFilter::Predict(KalmanBoxState* s, double dt) {
  const double h = s->mean[3];
  Vec8 std;
  std << kStdWeightPosition * h, kStdWeightPosition * h, 1e-2, kStdWeightPosition * h,
      kStdWeightVelocity * h, kStdWeightVelocity * h, 1e-5, kStdWeightVelocity * h;
  Mat8 F = Mat8::Identity();
  for (int i = 0; i < 4; ++i) F(i, 4 + i) = dt;
  // Process noise per frame, accumulated over dt frames.
  const Mat8 Q = (std.cwiseProduct(std) * dt).asDiagonal();
  s->mean = F * s->mean;
  s->covariance = F * s->covariance * F.transpose() + Q;
}

void KalmanBoxFilter::Update(KalmanBoxState* s, const Eigen::Vector4d& z) {
  const double h = s->mean[3];
  Eigen::Vector4d std(kStdWeightPosition * h, kStdWeightPosition * h, 1e-1, kStdWeightPosition * h);
  const Eigen::Matrix4d R = std.cwiseProduct(std).asDiagonal();
  // H selects the first four state entries.
  const Eigen::Vector4d projected = s->mean.head<4>();
  const Eigen::Matrix4d S = s->covariance.topLeftCorner<4, 4>() + R;
  const Eigen::Matrix<double, 8, 4> PHt = s->covariance.leftCols<4>();
  const Eigen::Matrix<double, 8, 4> K = S.llt().solve(PHt.transpose()).transpose();
  s->mean += K * (z - projected);
  s->covariance -= K * S * K.transpose();
}

}  // namespace silbench::perception
