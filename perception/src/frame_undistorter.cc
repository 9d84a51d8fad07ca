#include "silbench/perception/frame_undistorter.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace silbench::perception {

struct FrameUndistorter::Impl {
  CameraIntrinsics built_for;
  bool built = false;
  cv::Mat map1, map2;   // fixed-point maps for colour (bilinear)
  cv::Mat nearest_map;  // float map for depth (nearest)

  static bool Same(const CameraIntrinsics& a, const CameraIntrinsics& b) {
    return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
           a.cx == b.cx && a.cy == b.cy && a.distortion == b.distortion;
  }

  void Build(const CameraIntrinsics& k) {
    const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    const cv::Mat D(1, 5, CV_64F, const_cast<double*>(k.distortion.data()));
    const cv::Size size(k.width, k.height);
    cv::initUndistortRectifyMap(K, D, cv::noArray(), K, size, CV_16SC2, map1, map2);
    cv::Mat my;
    cv::initUndistortRectifyMap(K, D, cv::noArray(), K, size, CV_32FC2, nearest_map, my);
    built_for = k;
    built = true;
  }
};

FrameUndistorter::FrameUndistorter() : impl_(std::make_unique<Impl>()) {}
FrameUndistorter::~FrameUndistorter() = default;

SensorFrame FrameUndistorter::Undistort(const SensorFrame& frame) {
  const CameraIntrinsics& k = frame.camera.intrinsics;
  if (!k.HasDistortion()) return frame;
  if (!impl_->built || !Impl::Same(impl_->built_for, k)) impl_->Build(k);
  SensorFrame out = frame;
  out.camera.intrinsics.distortion = {};
  if (!frame.rgb.data.empty()) {
    const cv::Mat src(frame.rgb.height, frame.rgb.width, CV_8UC3,
                      const_cast<std::uint8_t*>(frame.rgb.data.data()));
    cv::Mat dst(out.rgb.height, out.rgb.width, CV_8UC3, out.rgb.data.data());
    cv::remap(src, dst, impl_->map1, impl_->map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  }
  if (!frame.depth.data.empty()) {
    const cv::Mat src(frame.depth.height, frame.depth.width, CV_32FC1,
                      const_cast<float*>(frame.depth.data.data()));
    cv::Mat dst(out.depth.height, out.depth.width, CV_32FC1, out.depth.data.data());
    cv::remap(src, dst, impl_->nearest_map, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT);
  }
  return out;
}

}  // namespace silbench::perception
