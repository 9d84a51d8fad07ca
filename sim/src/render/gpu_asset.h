// An Asset (gltf_asset.h) uploaded to a GL context: its textures (RGBA8, mipmapped, repeating)
// and, per primitive, a vertex array of interleaved position, normal (3 floats each) and uv
// (2 floats) with its triangle indices, base colour and texture; and the bounds of the asset's
// vertices (asset frame, metres), for the rows its draws may cover. The context must be current.
// Private to sim/render.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "gl_api.h"
#include "silbench/sim/render/gltf_asset.h"

namespace silbench::sim::render {

struct GpuPrimitive {
  GLuint vao = 0;
  GLuint vbo = 0;
  GLuint ebo = 0;
  GLsizei index_count = 0;
  Eigen::Vector4f base_color;
  int texture = -1;         // index into Renderer::Impl::textures
  int relief_texture = -1;  // likewise; MeshPrimitive's relief and gloss
  float relief_height = 0.0f, specular = 0.0f, shininess = 1.0f;
  bool per_pixel() const { return relief_texture >= 0 || specular > 0.0f; }
};

struct GpuAsset {
  std::vector<GpuPrimitive> primitives;
  Eigen::Vector3d lo{0.0, 0.0, 0.0}, hi{0.0, 0.0, 0.0};  // bounds of the vertices, asset frame
};

// The bounds' 8 corners (asset frame, homogeneous); `a` must have vertices (lo <= hi).
std::array<Eigen::Vector4d, 8> BoundsCorners(const GpuAsset& a);

// Whether the clip-space points `q` (homogeneous) all lie outside one plane of the view volume
// (-w <= x, y, z <= w): GL clips everything inside their convex hull, so it draws no pixel.
bool OutsideClipVolume(const std::array<Eigen::Vector4d, 8>& q);

// Clip coordinates -> the clip coordinates of the sub-volume that draws only framebuffer rows
// [begin, end) of a `height`-row viewport (with two rows of margin for the rasteriser's
// rounding): y is scaled and shifted so that those rows span -w..w, x and z stay. A bound that
// OutsideClipVolume puts outside it after this matrix draws no pixel in the rows, so a
// scissored band may leave it out.
Eigen::Matrix4d RowBandClip(int height, int begin, int end);

// Uploads `asset`: its textures are appended to *textures (the renderer's list, shared by every
// asset) and its primitives name them by their index there; each primitive's vertex array takes
// its per-instance attributes (lit_programs.h) from `instance_buffer`.
GpuAsset UploadAsset(const GlApi& gl, const Asset& asset, std::vector<GLuint>* textures,
                     GLuint instance_buffer);

}  // namespace silbench::sim::render
