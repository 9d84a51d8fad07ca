// Rasterises a list of mesh instances with one camera into RGB, metric depth and instance ids.
// OpenGL (through a GlContext) and GLM stay inside the implementation; this header speaks Eigen.
//
// Output conventions: row 0 is the top image row; depth is the camera-frame z in metres,
// linearised from the float depth buffer, 0 where nothing was drawn; ids are the DrawItem's
// instance_id, 0 for background.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "silbench/core/camera_model.h"
#include "silbench/core/image.h"
#include "silbench/sim/render/gl_context.h"
#include "silbench/sim/render/gltf_asset.h"

namespace silbench::sim::render {

struct DrawItem {
  int asset = 0;                                       // handle from Renderer::AddAsset
  Eigen::Matrix4d X_WA = Eigen::Matrix4d::Identity();  // asset frame → world, may include scale
  Eigen::Vector3f color{1.0f, 1.0f, 1.0f};             // multiplies the asset's base colour
  Eigen::Vector2f uv_scale{1.0f, 1.0f};
  Eigen::Vector2f uv_offset{0.0f, 0.0f};
  std::uint16_t instance_id = 0;
  // Static scenery (fixed pose, colour and texture offset): drawn once into a cached layer that
  // later frames copy, as long as the camera, lighting and static items stay the same.
  bool is_static = false;
  // Casts a shadow of the sun onto the lighting's shadow receivers (a convex mesh: each shadow
  // pixel is darkened once). Only non-static items cast.
  bool casts_shadow = false;
};

// A plane that receives the casters' shadows: the points p with plane.xyz . p + plane.w = 0,
// plane.xyz the unit normal on the lit side, and within its bounds (each a half-space
// b.xyz . p + b.w >= 0, at most 6). A shadow replaces the sun's share of the receiver's light
// (ambient + sun * lambert -> ambient), drawn over the frame after every item: the cached static
// layer stays shadow-free and correct.
struct ShadowReceiver {
  Eigen::Vector4d plane{0.0, 0.0, 1.0, 0.0};
  std::vector<Eigen::Vector4d> bounds;
};

struct Lighting {
  Eigen::Vector3f sun_direction_W{0.0f, 0.0f, -1.0f};  // direction the light travels
  Eigen::Vector3f sun_color{1.0f, 1.0f, 1.0f};
  Eigen::Vector3f ambient{0.3f, 0.3f, 0.3f};
  std::vector<ShadowReceiver> shadow_receivers;  // empty: no shadows
};

// Image rows [begin, end).
struct RowBand {
  int begin = 0;
  int end = -1;  // -1: the whole image
};

struct RenderRequest {
  bool rgb = true;
  bool depth = true;
  bool ids = true;
  // With a band: only these rows are drawn and read into the full-size out images the request
  // names; their other rows keep what they held. For blur sub-frames, whose moving items stay in
  // a band, and for frames that change only where something moves.
  RowBand rows;
  // With a band: when the cached static layer had to be drawn anew (the camera, the lighting or
  // the static items changed), the whole frame is drawn and read instead, since rows outside the
  // band would hold the old scenery. Render's result says which happened.
  bool whole_if_static_redrawn = false;
};

struct RenderOutput {
  ImageRgb8 rgb;
  DepthImage depth;
  IdImage ids;
};

class Renderer {
 public:
  // backend: kAuto picks EGL on a GPU, OSMesa otherwise (gl_context.h).
  // Size in px. Throws std::runtime_error when no context can be made, a GL entry point is missing
  // or the framebuffer is incomplete.
  Renderer(int width, int height, GlBackend backend = GlBackend::kAuto);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads an asset's meshes and textures; returns its handle.
  int AddAsset(const Asset& asset);
  // Forgets every asset (their GPU memory is freed) and the cached static layer, keeping the GL
  // context and its compiled shaders: a renderer reused for a new scene draws as a new one.
  void ClearAssets();

  // Draws `items` seen by `camera` (its intrinsics must match the renderer's size). Returns the
  // rows drawn and read: the request's band, or {0, height} for a whole frame.
  // near, far in m. std::logic_error for a camera of another size, an item's unknown asset handle,
  // a band outside the image or out images not full-size for a band, or a GL error.
  RowBand Render(const CameraModel& camera, double near, double far,
                 const std::vector<DrawItem>& items, const Lighting& lighting,
                 const RenderRequest& request, RenderOutput* out);

  // Draws RGB in the band `rows` as Render does and adds each pixel's R, G, B, A (A is 255) into
  // *rgba_sum (4 per pixel, from the band's first row; its size must be that) instead of reading
  // them into an image: blur sub-frames summed without unpacking each.
  // std::logic_error as Render's, and when *rgba_sum's size is not 4 x the band's pixels.
  void RenderAccumulate(const CameraModel& camera, double near, double far,
                        const std::vector<DrawItem>& items, const Lighting& lighting,
                        const RowBand& rows, std::vector<std::uint16_t>* rgba_sum);

  // The image rows that the non-static items and their shadows may cover (conservative: their
  // bounding boxes' projections, and those of the boxes' shadows on the receivers, plus a
  // margin); {0, 0} when there is none.
  RowBand DynamicRows(const CameraModel& camera, double near, const std::vector<DrawItem>& items,
                      const Lighting& lighting = {}) const;

  // The cached static layer (what the last Render drew of the static items: no moving item, no
  // shadow) as colour and depth (linearised with `near` and `far` as Render's, 0 where nothing
  // was drawn); empty images before a Render with static items. Read back once per redraw of
  // the layer (a changed camera, lighting or static item list), then kept.
  const RenderOutput& StaticLayer(double near, double far);

  std::string Description() const;
  int width() const;
  int height() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace silbench::sim::render
