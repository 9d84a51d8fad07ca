#include "silbench/bench/loop/stereo_rig_calibration.h"

#include <stdexcept>
#include <string>

#include "silbench/core/errors.h"
#include "silbench/core/random.h"

namespace silbench::bench {
namespace {
constexpr std::uint64_t kCalibrationStream = 0x63616c69;  // "cali"
}  // namespace

perception::StereoCalibration CalibrateStereoRig(const LitchiBenchConfig& config,
                                                 sim::LitchiRig* rig) {
  const sim::CalibrationTargetConfig& t = config.rig.stereo.calibration;
  const auto views = rig->RenderCalibrationViews(StreamSeed(config.seed, kCalibrationStream));
  try {
    return perception::CalibrateStereo({t.inner_cols, t.inner_rows, t.square_m}, views);
  } catch (const std::runtime_error& e) {
    throw InputError(config.source_file, "stereo.calibration", 0,
                     std::string(e.what()) +
                         ": the board must fill the view better (distance_m, square_m, "
                         "max_tilt_deg), or set picking.stereo_calibration: nominal");
  }
}

}  // namespace silbench::bench
