// Fruits one by one: the classical instance split of a cluster's fruit region, and each fruit's
// 3D centre from an aligned depth image (the RGB-D localisation of
// shared/papers/litchi_drone_rgbd_detection.txt, with the robust depth the issue asks for).
//
// Split: the region's Euclidean distance transform has a local maximum at the centre of every
// fruit's largest inscribed disc; maxima at least `min_radius_px` deep are fruits unless they lie
// within `min_separation_px` of a deeper one or are joined to it by a saddle at least
// `merge_saddle` of the shallower one's depth (one fruit's ridge broken by a notch; two fruits
// meet at a narrow waist instead). Each region pixel goes to the fruit whose disc
// covers it deepest (largest r_k - |p - c_k|), which splits overlapping discs along the chord
// where their circles cross.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "silbench/core/camera_model.h"
#include "silbench/core/image.h"
#include "silbench/perception/picking/picking_point.h"

namespace silbench::perception {

struct FruitSplitConfig {
  double min_radius_px = 4.0;      // shallower maxima are noise of the region's outline
  double min_separation_px = 6.0;  // maxima closer than this are one fruit
  double merge_saddle = 0.7;       // maxima joined this deep (x the shallower radius): one fruit
  int max_fruits = 64;             // the deepest ones when there are more
  double max_hue_deg = 30.0;       // IsRedFruit's bound (applied by the caller)

  void Validate() const;  // ConfigError naming the field
  // For a view where a fruit looks `scale` times as large: radius and separation times scale.
  FruitSplitConfig Scaled(double scale) const;
};

struct FruitInstance {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // px, of its inscribed disc
  double radius_px = 0.0;                            // of that disc
  PixelRect box;                                     // of its pixels
  std::vector<int> pixels;                           // y * width + x, row-major order
};

// Instances in order of decreasing radius (ties: raster order of the centre).
// `region`: non-zero on fruit pixels; an empty or all-zero region gives none.
std::vector<FruitInstance> SplitFruits(const Image<std::uint8_t>& region,
                                       const FruitSplitConfig& config);

// Whether the instance is fruit-coloured: the median of its pixels' hue distance from red is at
// most `max_hue_deg` (the saturation split of the picking paper also takes green leaves).
// `rgb` is the image the pixels index; false when none of them lies inside it.
bool IsRedFruit(const ImageRgb8& rgb, const FruitInstance& fruit, double max_hue_deg);

// The fruit instances of `region` (a binary mask of fruit pixels): SplitFruits, then only the
// red ones (IsRedFruit with split.max_hue_deg).
std::vector<FruitInstance> RedFruits(const ImageRgb8& rgb, const Image<std::uint8_t>& region,
                                     const FruitSplitConfig& split);

struct FruitCentre {
  bool valid = false;
  Eigen::Vector3d camera = Eigen::Vector3d::Zero();  // m, camera frame (OpenCV axes)
  int support = 0;                                   // depth pixels of the median
};

// The fruit's centre: the median depth of its own pixels within `window_fraction` of its radius
// around its centre (all its pixels when none there have depth), plus `radius_offset` (the
// surface seen is a radius in front of the centre), back-projected through the disc's centre.
// depth in metres (0 = none), the size of the instance's image; invalid when no pixel has depth.
FruitCentre LocateFruit(const Image<float>& depth, const FruitInstance& fruit,
                        const CameraIntrinsics& intrinsics, double radius_offset,
                        double window_fraction = 0.5);

}  // namespace silbench::perception
