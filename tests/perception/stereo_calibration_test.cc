// The calibration by procedure: the rig's own renders of a checkerboard, calibrated as a lab
// does, give a sub-half-pixel reprojection RMS, the baseline within 1 % and the right camera's
// mounting error back.
#include "silbench/perception/stereo/stereo_calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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
  EXPECT_LT(cal.rms_px, 0.5);
  EXPECT_NEAR(cal.baseline_m(), c.rig.stereo.baseline, 0.01 * c.rig.stereo.baseline);
  EXPECT_NEAR(cal.left.fx, c.rig.stereo.fx, 0.01 * c.rig.stereo.fx);
  // The right camera's rotation from the left, as built: R_RL = R_CW(right) R_WC(left).
  const Eigen::Matrix3d R_true =
      rig.RightCameraAsBuilt().X_WC.linear().transpose() * rig.LeftCamera().X_WC.linear();
  const double angle_err_deg =
      Eigen::AngleAxisd(cal.R_RL * R_true.transpose()).angle() * 180.0 / M_PI;
  std::printf(
      "calibration: %d/%d views, RMS %.3f px (left %.3f, right %.3f), baseline %.5f m, "
      "fx %.1f px, rotation error %.4f deg\n",
      cal.views_used, cal.views, cal.rms_px, cal.left_rms_px, cal.right_rms_px, cal.baseline_m(),
      cal.left.fx, angle_err_deg);
  EXPECT_GT(Eigen::AngleAxisd(R_true).angle() * 180.0 / M_PI, 0.49);
  EXPECT_LT(angle_err_deg, 0.05);
}

}  // namespace
}  // namespace silbench
