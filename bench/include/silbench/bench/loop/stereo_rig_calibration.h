// The lab's stereo calibration routine run on the litchi rig (papers 002/003): the board's
// views the rig renders, then perception's calibration from their corners. Used by
// `silbench picking` and `preposition` when picking.stereo_calibration is procedure.
#pragma once

#include "silbench/bench/scene/litchi_bench_config.h"
#include "silbench/perception/stereo/stereo_calibration.h"
#include "silbench/sim/litchi_rig.h"

namespace silbench::bench {

// The lab's calibration routine on the rig: the board's views (stereo.calibration), their
// corners, OpenCV's stereoCalibrate. InputError naming stereo.calibration when the board is not
// found in enough views.
perception::StereoCalibration CalibrateStereoRig(const LitchiBenchConfig& config,
                                                 sim::LitchiRig* rig);

}  // namespace silbench::bench
