// The tube trigger bench with its camera: physics (BenchWorld) plus the D455-like RGB-D camera.
// Produces SensorFrames at the camera rate (what perception may see) and, separately, the
// ground truth of each frame (what only metrics and dataset writers may see).
//
// Frame i is captured at t_i = camera.first_frame_time + i / fps (mid-exposure). RGB averages
// `blur_subframes` renders spread over the exposure window (poses interpolated between physics
// steps); depth and instance ids are rendered at t_i.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "silbench/core/sensor_frame.h"
#include "silbench/sim/physics/bench_world.h"
#include "silbench/sim/render_size.h"
#include "silbench/sim/tube_bench_rig_config.h"

namespace silbench::sim {

namespace render {
class Renderer;
}

struct ObjectTruth {
  int id = 0;
  std::string class_name = "tube";
  double diameter = 0.0;
  std::array<double, 4> bbox_px{};  // x0, y0, x1, y1 of the projected silhouette, clipped
  double visible_fraction = 0.0;    // visible pixels / full projected silhouette area
  int visible_pixels = 0;
  double silhouette_area_px = 0.0;  // the whole projected silhouette, inside the image or not
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
};

struct FrameTruth {
  std::vector<ObjectTruth> objects;  // targets whose silhouette overlaps the image, ascending id
  std::vector<TargetPose> targets;   // every tube on the belt at t_capture (true poses)
  IdImage ids;                       // instance ids at t_capture
  double belt_position = 0.0;        // m
  double belt_speed = 0.0;           // m/s, true
};

// Wall time spent so far, for benchmarks and progress only (never feeds a result).
struct RigTiming {
  double physics_s = 0.0;  // stepping the world up to each frame's exposure
  double render_s = 0.0;   // drawing (all blur sub-frames), sensor noise, ground truth
  // render_s in parts:
  double capture_s = 0.0;         // planning the bands, the capture-time draw and its read-back
  double blur_s = 0.0;            // the other blur sub-frames: draws, read-backs, the average
  double lens_s = 0.0;            // the lens warp and the frame's copies of the images
  double noise_s = 0.0;           // auto exposure metering, imager and depth noise
  double truth_s = 0.0;           // ground-truth boxes and visible fractions
  std::int64_t whole_frames = 0;  // frames drawn whole (the first, and each new exposure)
};

struct RigFrame {
  SensorFrame sensor;
  FrameTruth truth;
};

// std::invalid_argument when the distortion needs a render over 8192 px (PinholeRenderIntrinsics).
RenderSize TubeBenchRenderSize(const CameraConfig& camera);

class TubeBenchRig {
 public:
  // Loads the assets (InputError naming the asset on failure) and creates the renderer; `seed`
  // is the run's (physics streams, sensor noise). With `shared` (its size must be the camera's)
  // it draws with that renderer, clearing its assets first; it must outlive the rig. Saves a GL
  // context and shader compilation per rig.
  // std::logic_error for an invalid config (RequireValid) or a shared renderer whose size is not
  // TubeBenchRenderSize; std::runtime_error without GL.
  TubeBenchRig(const TubeBenchRigConfig& config, std::uint64_t seed,
               render::Renderer* shared = nullptr);
  ~TubeBenchRig();
  TubeBenchRig(const TubeBenchRig&) = delete;
  TubeBenchRig& operator=(const TubeBenchRig&) = delete;

  // Simulates up to the end of the next frame's exposure and renders it.
  RigFrame NextFrame();

  // Each frame keeps the last one's images and draws, reads and warps again only the rows that
  // changed (where something moved then or moves now); with `whole`, every frame and every blur
  // sub-frame is drawn whole instead: the same bytes, slower (the reference the row updates and
  // the sub-frames' row bands are tested against).
  void DrawWholeFrames(bool whole);

  SimTime FrameTime(std::int64_t index) const;
  std::int64_t next_frame_index() const;
  const CameraModel& camera() const;
  const BenchWorld& world() const;
  BenchWorld& world();
  std::string RendererDescription() const;
  std::size_t SceneTriangleCount() const;  // triangles drawn in the last frame's t_capture render
  const RigTiming& timing() const;
  int BlurSubframes()
      const;  // sub-frames per exposure (1 without motion blur or with the fast one)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace silbench::sim
