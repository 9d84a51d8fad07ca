// The calibration by procedure: the rig's own renders of a checkerboard (through its cameras'
// error sources: exposure, noise, optics, lenses, tolerances, a board not quite flat), calibrated
// as a lab does, give a reprojection RMS of a real lab's few tenths of a pixel (0.1 to 0.5), the
// baseline within 1 %, each camera's focal length as built and the right camera's mounting
// error back.
#include "silbench/perception/stereo/stereo_calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/calib3d.hpp>

#include "silbench/bench/scene/scene_loader.h"
#include "silbench/io/png_io.h"
#include "silbench/sim/litchi_rig.h"
#include "test_util.h"

namespace silbench {
namespace {

silbench::bench::LitchiBenchConfig Litchi(const std::vector<std::string>& overrides) {
  silbench::bench::SceneLoadOptions o;
  o.overrides = overrides;
  return silbench::bench::LoadLitchiScene(
      silbench::testing::SourceDir() + "/scenes/litchi_bench.yaml", o);
}

perception::CheckerboardConfig BoardOf(const sim::CalibrationTargetConfig& t) {
  return {t.inner_cols, t.inner_rows, t.square_m};
}

TEST(StereoCalibrationTest, ProcedureRecoversTheRigWithinItsResidual) {
  const silbench::bench::LitchiBenchConfig c = Litchi({"stereo.error_rotation_deg=0.5"});
  sim::LitchiRig rig(c.rig, c.seed);
  const auto views = rig.RenderCalibrationViews(7);
  ASSERT_EQ(views.size(), static_cast<std::size_t>(c.rig.stereo.calibration.poses));
  if (std::getenv("SILBENCH_DUMP_CALIBRATION")) {
    io::WritePngRgb8(std::getenv("SILBENCH_DUMP_CALIBRATION"), views[0].first);
  }
  const perception::StereoCalibration cal =
      perception::CalibrateStereo(BoardOf(c.rig.stereo.calibration), views);
  EXPECT_GE(cal.views_used, cal.views - 2) << "the board is lost in too many views";
  EXPECT_GT(cal.rms_px, 0.1);
  EXPECT_LT(cal.rms_px, 0.5);
  EXPECT_NEAR(cal.baseline_m(), c.rig.stereo.baseline, 0.01 * c.rig.stereo.baseline);
  // The lens as built (its focal tolerance is 0.5 %), to within what the board's bow biases
  // (1.1 % measured: the model takes the board for flat).
  const double fx_built = rig.LeftCameraAsBuilt().intrinsics.fx;
  EXPECT_NEAR(cal.left.fx, fx_built, 0.02 * fx_built);
  EXPECT_NE(fx_built, c.rig.stereo.fx);
  // The right camera's rotation from the left, as built: R_RL = R_CW(right) R_WC(left).
  const Eigen::Matrix3d R_true =
      rig.RightCameraAsBuilt().X_WC.linear().transpose() * rig.LeftCameraAsBuilt().X_WC.linear();
  const double angle_err_deg =
      Eigen::AngleAxisd(cal.R_RL * R_true.transpose()).angle() * 180.0 / M_PI;
  std::printf(
      "calibration: %d/%d views, RMS %.3f px (left %.3f, right %.3f), baseline %.5f m, "
      "fx %.1f px (as built %.1f), rotation error %.4f deg\n",
      cal.views_used, cal.views, cal.rms_px, cal.left_rms_px, cal.right_rms_px, cal.baseline_m(),
      cal.left.fx, fx_built, angle_err_deg);
  // 0.5 deg set, plus the tolerances' 0.1 deg about each axis.
  EXPECT_GT(Eigen::AngleAxisd(R_true).angle() * 180.0 / M_PI, 0.3);
  // With a 24 deg field of view a rotation about the vertical axis and a shift of the principal
  // point look alike, so the rotation alone is known to a few tenths of a degree (0.13 measured)
  // while what matching and triangulation use, K and R together, is right: points 1 m in front
  // of the rig, imaged through the lenses as built and rectified with the estimate, lie on one
  // row and triangulate to their depth.
  EXPECT_LT(angle_err_deg, 0.5);
  const CameraModel L = rig.LeftCameraAsBuilt(), R = rig.RightCameraAsBuilt();
  double worst_row = 0.0, worst_depth = 0.0;
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) {
      const Eigen::Vector3d p_W = L.X_WC * Eigen::Vector3d(0.04 * i, 0.035 * j, 1.0);
      const auto rectify = [](const CameraIntrinsics& k, const Eigen::Matrix3d& R_rect,
                              const Eigen::Matrix<double, 3, 4>& P, const Eigen::Vector2d& px) {
        cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
        cv::Mat d(1, 5, CV_64F), Rm(3, 3, CV_64F), Pm(3, 4, CV_64F);
        for (int n = 0; n < 5; ++n) d.at<double>(n) = k.distortion[static_cast<std::size_t>(n)];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 4; ++c) {
            if (c < 3) Rm.at<double>(r, c) = R_rect(r, c);
            Pm.at<double>(r, c) = P(r, c);
          }
        std::vector<cv::Point2d> in{{px.x(), px.y()}}, out;
        cv::undistortPoints(in, out, K, d, Rm, Pm);
        return Eigen::Vector2d(out[0].x, out[0].y);
      };
      const Eigen::Vector2d l = rectify(cal.left, cal.R1, cal.P1, *L.ProjectWorld(p_W));
      const Eigen::Vector2d r = rectify(cal.right, cal.R2, cal.P2, *R.ProjectWorld(p_W));
      worst_row = std::max(worst_row, std::abs(l.y() - r.y()));
      const Eigen::Vector4d q = cal.Q * Eigen::Vector4d(l.x(), l.y(), l.x() - r.x(), 1.0);
      // Q gives the point in the rectified left frame: R1 times its left-camera coordinates.
      const Eigen::Vector3d p_rect = cal.R1 * (L.X_WC.inverse() * p_W);
      worst_depth = std::max(worst_depth, (q.head<3>() / q.w() - p_rect).norm());
    }
  }
  std::printf("rectified with the estimate: rows within %.3f px, points within %.4f m at 1 m\n",
              worst_row, worst_depth);
  EXPECT_LT(worst_row, 0.5);
  EXPECT_LT(worst_depth, 0.02);  // 11 mm measured: the focal length's bias
}

}  // namespace
}  // namespace silbench
