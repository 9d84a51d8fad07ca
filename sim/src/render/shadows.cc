#include "shadows.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <utility>

#include "gl_program.h"
#include "lit_programs.h"
#include "silbench/core/errors.h"

namespace silbench::sim::render {
namespace {

// Shadows: each caster flattened onto a receiver plane along the sun (u_shadow), clipped to the
// receiver's bounds and to the caster's part on the lit side; the colour attachment is multiplied
// by the receiver's shadow factor ambient / (ambient + sun * lambert).
constexpr const char* kShadowVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 3) in mat4 i_model;
uniform mat4 u_shadow;
uniform mat4 u_view_projection;
uniform vec4 u_plane;
uniform vec4 u_bounds[6];
uniform int u_bound_count;
out float gl_ClipDistance[7];
void main() {
  vec4 world = i_model * vec4(a_position, 1.0);
  vec4 flat_h = u_shadow * world;
  vec3 p = flat_h.xyz / flat_h.w;
  for (int i = 0; i < 6; ++i) {
    gl_ClipDistance[i] = i < u_bound_count ? dot(u_bounds[i].xyz, p) + u_bounds[i].w : 1.0;
  }
  gl_ClipDistance[6] = dot(u_plane.xyz, world.xyz / world.w) + u_plane.w;
  gl_Position = u_view_projection * vec4(p, 1.0);
}
)";

constexpr const char* kShadowFragmentShader = R"(#version 330 core
uniform vec3 u_factor;
layout(location = 0) out vec4 o_color;
void main() { o_color = vec4(u_factor, 1.0); }
)";

// The projection of points onto the plane n . p + w = 0 along the direction l (homogeneous).
Eigen::Matrix4d FlattenOnto(const Eigen::Vector4d& plane, const Eigen::Vector3d& l) {
  const Eigen::Vector3d n = plane.head<3>();
  const double nl = n.dot(l);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = nl * Eigen::Matrix3d::Identity() - l * n.transpose();
  m.topRightCorner<3, 1>() = -plane.w() * l;
  m(3, 3) = nl;
  return m;
}

// Whether the shadow of an asset (its bounds) at X_WA, flattened by `flatten` as the shadow
// shader flattens it (divided by w, then projected), lies wholly outside one plane of the view
// volume of `view_projection`.
bool ShadowOutsideView(const Eigen::Matrix4d& view_projection, const Eigen::Matrix4d& flatten,
                       const Eigen::Matrix4d& X_WA, const GpuAsset& a) {
  if (!(a.lo.x() <= a.hi.x())) return true;  // no vertices
  const Eigen::Matrix4d F = flatten * X_WA;
  std::array<Eigen::Vector4d, 8> q = BoundsCorners(a);
  for (Eigen::Vector4d& p : q) {
    const Eigen::Vector4d f = F * p;
    if (f.w() == 0.0) return false;  // (the sun along the plane: nothing to decide here)
    p = view_projection * Eigen::Vector4d(f.x() / f.w(), f.y() / f.w(), f.z() / f.w(), 1.0);
  }
  return OutsideClipVolume(q);
}

// The sun's share of a receiver's light taken away: ambient / (ambient + sun * lambert), per
// channel; 1 where the receiver faces away from the sun (no shadow to draw).
Eigen::Vector3f ShadowFactor(const Lighting& light, const Eigen::Vector3d& normal) {
  const Eigen::Vector3f to_sun = -light.sun_direction_W.normalized();
  const float lambert = std::max(0.0f, normal.cast<float>().normalized().dot(to_sun));
  Eigen::Vector3f f;
  for (int c = 0; c < 3; ++c) {
    const float lit = light.ambient[c] + light.sun_color[c] * lambert;
    f[c] = lit > 0.0f ? light.ambient[c] / lit : 1.0f;
  }
  return f;
}

// The convex hull of points that lie on a plane (normal `normal`), as a polygon in order.
std::vector<Eigen::Vector3d> HullOnPlane(const std::vector<Eigen::Vector3d>& points,
                                         const Eigen::Vector3d& normal) {
  const Eigen::Vector3d nz = normal.normalized();
  const Eigen::Vector3d u = nz.unitOrthogonal();
  const Eigen::Vector3d w = nz.cross(u);
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector3d>> p;
  for (const Eigen::Vector3d& q : points) p.push_back({{q.dot(u), q.dot(w)}, q});
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.first.x() < b.first.x() || (a.first.x() == b.first.x() && a.first.y() < b.first.y());
  });
  if (p.size() < 3) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& q : p) out.push_back(q.second);
    return out;
  }
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<std::size_t> hull;  // Andrew's monotone chain
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t start = hull.size();
    for (std::size_t j = 0; j < p.size(); ++j) {
      const std::size_t i = pass == 0 ? j : p.size() - 1 - j;
      while (hull.size() >= start + 2 &&
             cross(p[hull[hull.size() - 2]].first, p[hull.back()].first, p[i].first) <= 0.0) {
        hull.pop_back();
      }
      hull.push_back(i);
    }
    hull.pop_back();  // the chain's last point starts the other chain
  }
  std::vector<Eigen::Vector3d> out;
  for (const std::size_t i : hull) out.push_back(p[i].second);
  if (out.empty()) out.push_back(p.front().second);  // all points the same
  return out;
}

// The part of a convex polygon where bound.xyz . p + bound.w >= 0 (Sutherland-Hodgman).
std::vector<Eigen::Vector3d> ClipToHalfSpace(const std::vector<Eigen::Vector3d>& polygon,
                                             const Eigen::Vector4d& bound) {
  std::vector<Eigen::Vector3d> out;
  const auto f = [&](const Eigen::Vector3d& p) { return bound.head<3>().dot(p) + bound.w(); };
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector3d& a = polygon[i];
    const Eigen::Vector3d& b = polygon[(i + 1) % polygon.size()];
    const double fa = f(a), fb = f(b);
    if (fa >= 0.0) out.push_back(a);
    if ((fa >= 0.0) != (fb >= 0.0)) out.push_back(a + (b - a) * (fa / (fa - fb)));
  }
  return out;
}

}  // namespace

ShadowPass::ShadowPass(const GlApi& gl)
    : program_(LinkProgram(gl, kShadowVertexShader, kShadowFragmentShader)) {
  u_shadow_ = gl.GetUniformLocation(program_, "u_shadow");
  u_view_projection_ = gl.GetUniformLocation(program_, "u_view_projection");
  u_plane_ = gl.GetUniformLocation(program_, "u_plane");
  u_bounds_ = gl.GetUniformLocation(program_, "u_bounds");
  u_bound_count_ = gl.GetUniformLocation(program_, "u_bound_count");
  u_factor_ = gl.GetUniformLocation(program_, "u_factor");
}

void ShadowPass::Draw(const GlApi& gl, const Eigen::Matrix4d& view_projection,
                      const Eigen::Matrix4d& cull, const std::vector<DrawItem>& items,
                      const Lighting& light, const std::vector<GpuAsset>& assets,
                      GLuint instance_buffer) const {
  if (light.shadow_receivers.empty()) return;
  // A receiver's casters as instances (only their model matrices are read), consecutive casters
  // of one single-primitive asset in one draw, as Renderer::Draw batches them; a caster whose
  // bounds, flattened onto the receiver and projected, lie wholly outside one plane of the view
  // volume casts no shadow pixel and is left out (the flattened mesh lies within its flattened
  // bounds' hull).
  struct Run {
    const GpuPrimitive* primitive;
    std::size_t first, count;
  };
  std::vector<Run> runs;
  std::vector<InstanceData> instances;
  const auto casters = [&](const Eigen::Matrix4d& flatten) {
    runs.clear();
    instances.clear();
    int last_asset = -1;
    for (const DrawItem& item : items) {
      if (!item.casts_shadow || item.is_static) continue;
      const GpuAsset& a = assets.at(static_cast<std::size_t>(item.asset));
      if (ShadowOutsideView(cull, flatten, item.X_WA, a)) continue;
      InstanceData d{};
      const glm::mat4 model = ToGlm(item.X_WA);
      std::copy(glm::value_ptr(model), glm::value_ptr(model) + 16, d.model);
      if (a.primitives.size() == 1 && item.asset == last_asset) {
        instances.push_back(d);
        ++runs.back().count;
        continue;
      }
      for (const GpuPrimitive& p : a.primitives) {
        runs.push_back({&p, instances.size(), 1});
        instances.push_back(d);
      }
      last_asset = a.primitives.size() == 1 ? item.asset : -1;
    }
  };
  const Eigen::Vector3d l = light.sun_direction_W.cast<double>().normalized();
  const GLenum only0[] = {GL_COLOR_ATTACHMENT0, GL_NONE};
  gl.DrawBuffers(2, only0);
  gl.UseProgram(program_);
  const glm::mat4 vp = ToGlm(view_projection);
  gl.UniformMatrix4fv(u_view_projection_, 1, GL_FALSE, glm::value_ptr(vp));
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_ZERO, GL_SRC_COLOR);
  gl.DepthMask(GL_FALSE);
  gl.DepthFunc(GL_LEQUAL);
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(-1.0f, -4.0f);
  gl.Enable(GL_CULL_FACE);
  gl.CullFace(GL_FRONT);  // the projection's vertical flip mirrors the winding
  for (int i = 0; i < 7; ++i) gl.Enable(GL_CLIP_DISTANCE0 + static_cast<GLenum>(i));
  for (const ShadowReceiver& r : light.shadow_receivers) {
    SILBENCH_THROW_UNLESS(r.bounds.size() <= 6, "a shadow receiver has at most 6 bounds");
    const Eigen::Vector3f factor = ShadowFactor(light, r.plane.head<3>());
    if (factor == Eigen::Vector3f::Ones() || std::abs(r.plane.head<3>().dot(l)) < 1e-6) continue;
    const Eigen::Matrix4d flatten_d = FlattenOnto(r.plane, l);
    casters(flatten_d);
    if (runs.empty()) continue;
    gl.BindBuffer(GL_ARRAY_BUFFER, instance_buffer);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances.size() * sizeof(InstanceData)),
                  instances.data(), GL_STREAM_DRAW);
    const glm::mat4 flatten = ToGlm(flatten_d);
    gl.UniformMatrix4fv(u_shadow_, 1, GL_FALSE, glm::value_ptr(flatten));
    gl.Uniform4f(u_plane_, static_cast<float>(r.plane.x()), static_cast<float>(r.plane.y()),
                 static_cast<float>(r.plane.z()), static_cast<float>(r.plane.w()));
    float bounds[24] = {};
    for (std::size_t b = 0; b < r.bounds.size(); ++b) {
      for (int c = 0; c < 4; ++c)
        bounds[4 * b + static_cast<std::size_t>(c)] = static_cast<float>(r.bounds[b][c]);
    }
    gl.Uniform4fv(u_bounds_, 6, bounds);
    gl.Uniform1i(u_bound_count_, static_cast<GLint>(r.bounds.size()));
    gl.Uniform3f(u_factor_, factor.x(), factor.y(), factor.z());
    for (const Run& run : runs) {
      gl.BindVertexArray(run.primitive->vao);
      PointInstanceAttributes(gl, instance_buffer, run.first);
      gl.DrawElementsInstanced(GL_TRIANGLES, run.primitive->index_count, GL_UNSIGNED_INT, nullptr,
                               static_cast<GLsizei>(run.count));
    }
  }
  for (int i = 0; i < 7; ++i) gl.Disable(GL_CLIP_DISTANCE0 + static_cast<GLenum>(i));
  gl.Disable(GL_CULL_FACE);
  gl.Disable(GL_POLYGON_OFFSET_FILL);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_TRUE);
  gl.Disable(GL_BLEND);
  gl.BindVertexArray(0);
}

std::vector<Eigen::Vector3d> ShadowRegion(const std::vector<Eigen::Vector4d>& corners,
                                          const ShadowReceiver& receiver,
                                          const Eigen::Vector3d& l) {
  // The box flattened along the sun (a parallel projection, so the hull of the flattened corners
  // holds the flattened item), cut to the receiver's bounds as the shadow shader's clip distances
  // cut it.
  if (std::abs(receiver.plane.head<3>().dot(l)) < 1e-6) return {};
  const Eigen::Matrix4d flatten = FlattenOnto(receiver.plane, l);
  std::vector<Eigen::Vector3d> flat;
  for (const Eigen::Vector4d& c : corners) {
    const Eigen::Vector4d q = flatten * c;
    flat.push_back(q.head<3>() / q.w());
  }
  std::vector<Eigen::Vector3d> region = HullOnPlane(flat, receiver.plane.head<3>());
  for (const Eigen::Vector4d& bound : receiver.bounds) region = ClipToHalfSpace(region, bound);
  return region;
}

RowBand DynamicRowsOf(const CameraModel& camera, double n, const std::vector<DrawItem>& items,
                      const Lighting& light, const std::vector<GpuAsset>& assets, int height) {
  const Eigen::Isometry3d X_CW = camera.X_WC.inverse();
  const CameraIntrinsics& k = camera.intrinsics;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double v_lo = kInf, v_hi = -kInf;
  bool anywhere = false;
  // The rows of a convex region given by its vertices (its projection lies within theirs);
  // a region wholly above or below the image adds none.
  const auto add = [&](const std::vector<Eigen::Vector3d>& points) {
    double lo = kInf, hi = -kInf;
    for (const Eigen::Vector3d& p : points) {
      const Eigen::Vector3d pc = X_CW * p;
      if (pc.z() <= n) {
        anywhere = true;  // reaches the near plane: anywhere
        return;
      }
      const double v = k.fy * pc.y() / pc.z() + k.cy;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (hi < -3.0 || lo > height + 3.0) return;
    v_lo = std::min(v_lo, lo);
    v_hi = std::max(v_hi, hi);
  };
  const Eigen::Vector3d l = light.sun_direction_W.cast<double>().normalized();
  for (const DrawItem& item : items) {
    if (item.is_static) continue;
    const GpuAsset& a = assets.at(static_cast<std::size_t>(item.asset));
    if (!(a.lo.x() <= a.hi.x())) continue;  // no vertices
    std::vector<Eigen::Vector4d> corners;
    for (int c = 0; c < 8; ++c) {
      corners.push_back(item.X_WA * Eigen::Vector4d((c & 1) ? a.hi.x() : a.lo.x(),
                                                    (c & 2) ? a.hi.y() : a.lo.y(),
                                                    (c & 4) ? a.hi.z() : a.lo.z(), 1.0));
    }
    std::vector<Eigen::Vector3d> box;
    for (const Eigen::Vector4d& c : corners) box.push_back(c.head<3>() / c.w());
    add(box);
    if (!item.casts_shadow) continue;
    // Its shadow on each receiver (shadows.h).
    for (const ShadowReceiver& r : light.shadow_receivers) {
      const std::vector<Eigen::Vector3d> region = ShadowRegion(corners, r, l);
      if (!region.empty()) add(region);
    }
  }
  if (anywhere) return {0, height};
  if (!(v_lo <= v_hi)) return {0, 0};
  // Two rows of margin for the rasteriser's rounding.
  const int b = static_cast<int>(std::floor(std::max(v_lo, -1.0e6))) - 2;
  const int e = static_cast<int>(std::ceil(std::min(v_hi, 1.0e6))) + 3;
  return {std::clamp(b, 0, height), std::clamp(e, 0, height)};
}

}  // namespace silbench::sim::render
