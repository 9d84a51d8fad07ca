// The cameras of the litchi picking bench looking at a hanging cluster: the parallel stereo rig of
// papers 002/003 (rectified pair, optional calibration error of the right camera, ground-truth
// disparity) and the D435-like RGB-D camera (depth noise model of sensors.md). Renders a
// ClusterSnapshot; the ground truth of each view (cluster box, projected picking point, per-fruit
// visible fraction) comes with it and is meant for metrics and dataset writers only.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "silbench/core/camera_model.h"
#include "silbench/core/image.h"
#include "silbench/sim/litchi_rig_config.h"
#include "silbench/sim/orchard.h"
#include "silbench/sim/physics/litchi_cluster.h"
#include "silbench/sim/render_size.h"

namespace silbench::sim {

namespace render {
class Renderer;
}

// Instance ids in the id images. Fruits are numbered over the scene's clusters in order (cluster
// 0's fruit i is 1 + i, the next cluster's continue after its last), below kStemInstanceId;
// cluster c's stems are kStemInstanceId + c; every leaf (the clusters' and the canopy's) is
// kLeafInstanceId + its index (capped at 999), the wood kBranchInstanceId; the orchard's
// background trees and ground kSceneryInstanceId; the sky 0, as nothing drawn.
constexpr std::uint16_t kStemInstanceId = 1000;
constexpr std::uint16_t kLeafInstanceId = 2000;
constexpr std::uint16_t kBranchInstanceId = 3000;
constexpr std::uint16_t kSceneryInstanceId = 3001;
constexpr int kMaxSceneFruits = kStemInstanceId - 1;  // 999
constexpr int kMaxSceneClusters = 64;

// One cluster as posed for a view.
struct PosedCluster {
  const ClusterSpec* spec = nullptr;
  const ClusterSnapshot* pose = nullptr;
  const ClusterTruth* truth = nullptr;
};

// What the rig sees: the clusters, and the orchard's scenery around them (null: the lab's flat
// backdrop 1 m behind the first cluster).
struct LitchiScene {
  std::vector<PosedCluster> clusters;
  const OrchardSpec* orchard = nullptr;
};

struct FruitView {
  int fruit = 0;                  // index into the cluster's fruits
  double visible_fraction = 0.0;  // visible pixels / projected ellipse area, 0..1
  int visible_pixels = 0;
  double projected_area_px = 0.0;  // the whole fruit's projected disc, inside the image or not
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // projected centre
};

// Ground truth of one cluster in one view.
struct ClusterViewTruth {
  int first_fruit_id = 1;  // its fruit i has instance id first_fruit_id + i
  bool cluster_visible = false;
  double box_px[4] = {0, 0, 0, 0};  // x0, y0, x1, y1 of the fruits' pixels (edges)
  Eigen::Vector2d picking_px = Eigen::Vector2d::Zero();  // P' projected
  double picking_depth = 0.0;                            // m, along the optical axis
  bool picking_in_image = false;
  std::vector<FruitView> fruits;
  // The view's images (the first cluster's truth only; empty in the others of a scene):
  IdImage ids;
  DepthImage depth;  // true depth along the optical axis, 0 where nothing was drawn
};

struct StereoFrame {
  ImageRgb8 left, right;  // rectified images (the right one drawn with the calibration error)
  CameraModel left_camera, right_camera;  // the rectified calibration matching must use
  double baseline = 0.0;                  // m
  Image<float> disparity;                 // ground truth, left image, px (0: nothing drawn)
  // The first cluster's truth with the view's id and depth images; as the right camera really saw
  // it (calibration error included).
  ClusterViewTruth left_truth;
  ClusterViewTruth right_truth;
  // Every cluster of the scene, in its order (the first is left_truth without the images).
  std::vector<ClusterViewTruth> left_clusters, right_clusters;
  double exposure_s = 0.0, gain = 1.0;  // the pair's setting (physical imaging; 0: ideal)
};

struct RgbdFrame {
  ImageRgb8 rgb;
  DepthImage depth;  // with the sensor's noise model, 0 = invalid
  CameraModel camera;
  ClusterViewTruth truth;                  // the first cluster's, with the view's images
  std::vector<ClusterViewTruth> clusters;  // every cluster's (the first without the images)
  double exposure_s = 0.0, gain = 1.0;     // the colour imager's setting (0: ideal imaging)
};

// The renderers' sizes for a rig's cameras (shared renderers must have them): the image, padded
// for the lens under physical imaging (the stereo pair's for its tolerances' widest lens).
RenderSize LitchiStereoRenderSize(const LitchiRigConfig& config);
RenderSize LitchiRgbdRenderSize(const LitchiRigConfig& config);

class LitchiRig {
 public:
  // Loads the assets (fruit, stem, leaf, box .gltf in config.assets_dir; InputError naming the
  // file on failure) and creates the renderers; `seed` draws the noise banks. With shared
  // renderers (sizes of the stereo and RGB-D cameras) it draws with them, clearing their assets
  // first; they must outlive the rig.
  // std::logic_error for an invalid config (RequireValid) or a shared renderer of another size;
  // std::runtime_error when no GL context can be made.
  LitchiRig(const LitchiRigConfig& config, std::uint64_t seed, render::Renderer* stereo = nullptr,
            render::Renderer* rgbd = nullptr);
  ~LitchiRig();
  LitchiRig(const LitchiRig&) = delete;
  LitchiRig& operator=(const LitchiRig&) = delete;

  // `view_seed` draws the image noise. The scene has at least one cluster, at most
  // kMaxSceneClusters with kMaxSceneFruits fruits together (std::invalid_argument).
  // Without `right` only the left view is drawn (the right image, truths and clusters stay
  // empty); the left one is the same as with it.
  StereoFrame RenderStereo(const LitchiScene& scene, std::uint64_t view_seed, bool right = true);
  RgbdFrame RenderRgbd(const LitchiScene& scene, std::uint64_t view_seed);
  // One cluster in front of the lab's backdrop.
  StereoFrame RenderStereo(const ClusterSpec& spec, const ClusterSnapshot& pose,
                           const ClusterTruth& truth, std::uint64_t view_seed);
  RgbdFrame RenderRgbd(const ClusterSpec& spec, const ClusterSnapshot& pose,
                       const ClusterTruth& truth, std::uint64_t view_seed);

  // The calibration routine's views: the board of config.stereo.calibration at its poses (drawn
  // from `seed`), each seen by the left camera and the right camera as built, with image noise.
  std::vector<std::pair<ImageRgb8, ImageRgb8>> RenderCalibrationViews(std::uint64_t seed);

  // The rectified stereo calibration (left camera; the right one is `baseline` to its right).
  CameraModel LeftCamera() const;
  CameraModel RightCamera() const;
  // The cameras as built (mounting error; with physical imaging also the tolerances and the
  // lens distortion): what the images show.
  CameraModel LeftCameraAsBuilt() const;
  CameraModel RightCameraAsBuilt() const;
  CameraModel RgbdCamera() const;
  // Moves the RGB-D camera (still looking along +y) for the views that follow: a camera on a
  // platform driving along the row.
  // position_W in metres, not checked.
  void SetRgbdPosition(const Eigen::Vector3d& position_W);
  // The RGB-D camera's velocity while it exposes (m/s, world; zero by default): a rolling shutter
  // (rgbd.rolling_shutter_ms) exposes its rows from where the camera was then. Not checked.
  void SetRgbdVelocity(const Eigen::Vector3d& velocity_W);
  // true: the RGB-D views that follow are one video (physical imaging): the first meters its
  // exposure on itself, each next one takes the setting the auto exposure left after the last
  // (render/imager.h NextExposure), as a running camera's does, without a metering render.
  // false (the default): every view is a still, metered on itself. Either call restarts.
  void SetRgbdVideo(bool video);
  // false: the RGB-D views that follow leave RgbdFrame::depth empty (the D435's depth field,
  // rgbd.depth, is not formed; the colour, the truths and their depth are the same as with it),
  // for a consumer that looks at the colour only. true by default.
  void SetRgbdSensorDepth(bool wanted);
  std::size_t LastTriangleCount() const;
  std::string RendererDescription() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace silbench::sim
