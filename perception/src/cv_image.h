// Private to perception/: SILBench images as OpenCV matrices.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "silbench/core/image.h"

namespace silbench::perception {

// The grey image of an RGB one (OpenCV's weights).
inline cv::Mat GreyOf(const ImageRgb8& im) {
  const cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data.data()));
  cv::Mat g;
  cv::cvtColor(rgb, g, cv::COLOR_RGB2GRAY);
  return g;
}

}  // namespace silbench::perception
