// Images through a distorting lens: the renderer draws an ideal pinhole image, and LensWarp
// resamples it into the image a lens with Brown-Conrady distortion forms (each output pixel looks
// up where its ray lands in the pinhole image). The pinhole render keeps the focal lengths and
// is padded so that it holds every ray of the distorted image (a barrel lens sees wider than its
// pinhole of the same focal length).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "silbench/core/camera_model.h"
#include "silbench/core/image.h"

namespace silbench::sim::render {

// The pinhole intrinsics to render with for a camera with `lens` intrinsics (its distortion):
// same fx, fy; size and principal point padded to cover the lens image's rays, with two pixels
// to spare for interpolation. Without distortion: `lens` itself (distortion zero).
// std::invalid_argument when the padded render would exceed 8192 px.
CameraIntrinsics PinholeRenderIntrinsics(const CameraIntrinsics& lens);

class LensWarp {
 public:
  // `pinhole`: PinholeRenderIntrinsics(lens), or any render covering the lens's rays (not
  // checked; rays outside it read its border pixels).
  LensWarp(const CameraIntrinsics& lens, const CameraIntrinsics& pinhole);
  // The lens image from the pinhole render: bilinear for colour; nearest for depth and ids (a
  // depth or an id is not blended across an edge). A pinhole's camera-frame depth is the lens
  // image's: the same ray meets the same point.
  // Only lens rows [row_begin, row_end) are written when row_end >= 0 (the others keep what
  // they held); the whole image otherwise.
  // `pinhole` must have the pinhole intrinsics' size (not checked); `lens` is reallocated at the
  // lens size when its size differs.
  void Rgb(const ImageRgb8& pinhole, ImageRgb8* lens, int row_begin = 0, int row_end = -1) const;
  void Depth(const DepthImage& pinhole, DepthImage* lens, int row_begin = 0,
             int row_end = -1) const;
  void Ids(const IdImage& pinhole, IdImage* lens, int row_begin = 0, int row_end = -1) const;

  // The lens rows [*begin, *end) that read any of the pinhole rows [src_begin, src_end): the
  // rows to warp again when only those pinhole rows changed ({0, 0} for an empty source).
  void RowsReading(int src_begin, int src_end, int* begin, int* end) const;

 private:
  int width_ = 0, height_ = 0, src_width_ = 0;
  std::vector<std::int32_t> top_left_;  // source pixel index of the bilinear footprint
  // Bilinear weights of the four samples (top-left, top-right, bottom-left, bottom-right),
  // 1/128 px steps, summing to 2^14.
  std::vector<std::array<std::uint16_t, 4>> weights_;
  std::vector<std::int32_t> nearest_;  // source pixel index of the nearest sample
  // Per lens row, the first and last pinhole row any of its samples reads.
  std::vector<std::int32_t> src_row_lo_, src_row_hi_;
};

// A lens warp for the intrinsics, from the last few built in this process (thread-safe): building
// one undistorts every pixel (tens of milliseconds at 848x480, a quarter of a second at
// 1600x1200), and the rigs of a worker (a sweep's passes, a dataset's views) mostly share their
// cameras. A LensWarp is immutable once built.
std::shared_ptr<const LensWarp> SharedLensWarp(const CameraIntrinsics& lens,
                                               const CameraIntrinsics& pinhole);

}  // namespace silbench::sim::render
