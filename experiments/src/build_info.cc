#include "silbench/experiments/build_info.h"

#include <opencv2/core/version.hpp>

namespace silbench::experiments {

std::string SilbenchVersion() { return SILBENCH_VERSION; }
std::string OpenCvVersion() { return "OpenCV " CV_VERSION; }

}  // namespace silbench::experiments
