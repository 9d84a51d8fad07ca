// Shadows of the sun. Each caster (a moving DrawItem with casts_shadow, a convex mesh) is
// flattened along the sun onto each ShadowReceiver's plane (renderer.h), clipped to the
// receiver's bounds and to the caster's part on the lit side, and drawn over the frame: the colour
// attachment is multiplied by the receiver's shadow factor ambient / (ambient + sun * lambert);
// ids and depth stay. Also the regions those shadows may cover, for the rows that change
// (Renderer::DynamicRows). World frame, metres; the sun's direction is the one light travels.
// Private to sim/render.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "gl_api.h"
#include "gpu_asset.h"
#include "silbench/sim/render/renderer.h"

namespace silbench::sim::render {

// The shadow program (linked once per context) and the pass that draws with it.
class ShadowPass {
 public:
  ShadowPass() = default;
  // Links the shadow program and looks up its uniforms; the context must be current.
  explicit ShadowPass(const GlApi& gl);

  // The casters' shadows over what is drawn in the bound framebuffer: colour only (ids and depth
  // stay), depth-tested against the frame so that what stands in front of a shadow hides it.
  // Back faces of the flattened casters are culled: a convex caster darkens each shadow pixel
  // once. `assets` are the renderer's, indexed by DrawItem::asset; the casters' instances go
  // through `instance_buffer` (the renderer's, which the assets' vertex arrays read). Casters
  // whose shadow lies outside the clip volume `cull` (the view's, or a row band's) are left out.
  void Draw(const GlApi& gl, const Eigen::Matrix4d& view_projection, const Eigen::Matrix4d& cull,
            const std::vector<DrawItem>& items, const Lighting& light,
            const std::vector<GpuAsset>& assets, GLuint instance_buffer) const;

  GLuint program() const { return program_; }

 private:
  GLuint program_ = 0;
  GLint u_shadow_ = -1, u_view_projection_ = -1, u_plane_ = -1, u_bounds_ = -1, u_bound_count_ = -1,
        u_factor_ = -1;
};

// Where a box's shadow may fall on `receiver`: the box (its 8 corners, world, homogeneous)
// flattened along the sun direction `l` (unit), cut to the receiver's bounds; a convex polygon on
// the receiver's plane, empty where it misses the bounds or the sun grazes the plane.
std::vector<Eigen::Vector3d> ShadowRegion(const std::vector<Eigen::Vector4d>& corners,
                                          const ShadowReceiver& receiver, const Eigen::Vector3d& l);

// Renderer::DynamicRows: the image rows (of `height`) that the non-static items and their
// shadows on `light`'s receivers may cover (their bounds' projections, two rows of margin);
// `assets` are the renderer's, indexed by DrawItem::asset.
RowBand DynamicRowsOf(const CameraModel& camera, double near, const std::vector<DrawItem>& items,
                      const Lighting& light, const std::vector<GpuAsset>& assets, int height);

}  // namespace silbench::sim::render
