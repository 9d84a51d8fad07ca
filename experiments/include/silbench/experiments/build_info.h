// What this binary was built from, for reports.
#pragma once

#include <string>

namespace silbench::experiments {

// `git describe --always --dirty --abbrev=12` of the source tree when the binary was built
// ("unknown" outside a git checkout).
std::string BuildGitCommit();

// "0.1.0": the project version.
std::string SilbenchVersion();

// The versions of the libraries a report names: Bullet, OpenCV (the GL renderer is reported by
// the rig that drew the frames).
std::string OpenCvVersion();

}  // namespace silbench::experiments
