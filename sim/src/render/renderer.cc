#include "silbench/sim/render/renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <stdexcept>
#include <utility>

#include "gl_api.h"
#include "silbench/core/errors.h"
#include "silbench/sim/render/gl_context.h"

namespace silbench::sim::render {
namespace {

// Lambert lighting per vertex (Gouraud): exact for the flat boxes, and the 32-sided tubes shade
// smoothly; it halves llvmpipe's per-pixel cost compared with per-fragment lighting.
constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_model;
uniform mat4 u_view_projection;
uniform mat3 u_normal_matrix;
uniform vec2 u_uv_scale;
uniform vec2 u_uv_offset;
uniform vec4 u_base_color;
uniform vec3 u_to_sun_W;
uniform vec3 u_sun_color;
uniform vec3 u_ambient;
out vec3 v_color;
out vec2 v_uv;
void main() {
  gl_Position = u_view_projection * (u_model * vec4(a_position, 1.0));
  vec3 n = normalize(u_normal_matrix * a_normal);
  float lambert = max(dot(n, u_to_sun_W), 0.0);
  v_color = u_base_color.rgb * (u_ambient + u_sun_color * lambert);
  v_uv = a_uv * u_uv_scale + u_uv_offset;
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 v_color;
in vec2 v_uv;
uniform int u_has_texture;
uniform sampler2D u_texture;
uniform uint u_instance_id;
layout(location = 0) out vec4 o_color;
layout(location = 1) out uint o_id;
void main() {
  vec3 c = v_color;
  if (u_has_texture != 0) c *= texture(u_texture, v_uv).rgb;
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
  o_id = u_instance_id;
}
)";

// Shadows: each caster flattened onto a receiver plane along the sun (u_shadow), clipped to the
// receiver's bounds and to the caster's part on the lit side; the colour attachment is multiplied
// by the receiver's shadow factor ambient / (ambient + sun * lambert).
constexpr const char* kShadowVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_model;
uniform mat4 u_shadow;
uniform mat4 u_view_projection;
uniform vec4 u_plane;
uniform vec4 u_bounds[6];
uniform int u_bound_count;
out float gl_ClipDistance[7];
void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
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

GLuint Compile(const GlApi& gl, GLenum type, const char* src) {
  GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    gl.GetShaderInfoLog(s, sizeof(log), nullptr, log);
    throw std::runtime_error(std::string("GL shader compile failed: ") + log);
  }
  return s;
}

glm::mat4 ToGlm(const Eigen::Matrix4d& m) {
  glm::mat4 g(1.0f);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) g[c][r] = static_cast<float>(m(r, c));
  return g;
}

struct GpuPrimitive {
  GLuint vao = 0;
  GLuint vbo = 0;
  GLuint ebo = 0;
  GLsizei index_count = 0;
  Eigen::Vector4f base_color;
  int texture = -1;  // index into Impl::textures
};

struct GpuAsset {
  std::vector<GpuPrimitive> primitives;
  Eigen::Vector3d lo{0.0, 0.0, 0.0}, hi{0.0, 0.0, 0.0};  // bounds of the vertices, asset frame
};

GLuint Link(const GlApi& gl, const char* vertex, const char* fragment) {
  const GLuint vs = Compile(gl, GL_VERTEX_SHADER, vertex);
  const GLuint fs = Compile(gl, GL_FRAGMENT_SHADER, fragment);
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, vs);
  gl.AttachShader(program, fs);
  gl.LinkProgram(program);
  GLint ok = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("GL program link failed");
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  return program;
}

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

struct Renderer::Impl {
  int width;
  int height;
  std::unique_ptr<GlContext> context;
  GlApi gl;  // the context's entry points
  GLuint program = 0;
  GLuint shadow_program = 0;
  GLint us_model = -1, us_shadow = -1, us_vp = -1, us_plane = -1, us_bounds = -1, us_count = -1,
        us_factor = -1;
  GLuint fbo = 0;
  GLuint color_rb = 0;
  GLuint id_rb = 0;
  GLuint depth_rb = 0;
  std::vector<GpuAsset> assets;
  std::vector<GLuint> textures;
  GLint u_model = -1, u_vp = -1, u_nm = -1, u_uv_scale = -1, u_uv_offset = -1, u_base = -1,
        u_has_tex = -1, u_tex = -1, u_sun = -1, u_sun_color = -1, u_ambient = -1, u_id = -1;
  std::vector<float> depth_buffer;
  std::vector<std::uint8_t> rgba_buffer;  // colour read-backs (ReadRgb)

  // The static layer: an FBO like the main one, and what it was drawn with.
  GLuint static_fbo = 0;
  GLuint static_rbs[3] = {0, 0, 0};
  bool static_valid = false;
  bool has_copy_image = false;  // glCopyImageSubData (GL 4.3 / ARB_copy_image)
  Eigen::Matrix4d static_vp = Eigen::Matrix4d::Zero();
  Lighting static_lighting;
  std::vector<DrawItem> static_items;

  Impl(int w, int h, GlBackend backend)
      : width(w), height(h), context(CreateGlContext(backend)), gl(LoadGlApi(*context)) {
    program = Link(gl, kVertexShader, kFragmentShader);
    shadow_program = Link(gl, kShadowVertexShader, kShadowFragmentShader);
    us_model = gl.GetUniformLocation(shadow_program, "u_model");
    us_shadow = gl.GetUniformLocation(shadow_program, "u_shadow");
    us_vp = gl.GetUniformLocation(shadow_program, "u_view_projection");
    us_plane = gl.GetUniformLocation(shadow_program, "u_plane");
    us_bounds = gl.GetUniformLocation(shadow_program, "u_bounds");
    us_count = gl.GetUniformLocation(shadow_program, "u_bound_count");
    us_factor = gl.GetUniformLocation(shadow_program, "u_factor");
    u_model = gl.GetUniformLocation(program, "u_model");
    u_vp = gl.GetUniformLocation(program, "u_view_projection");
    u_nm = gl.GetUniformLocation(program, "u_normal_matrix");
    u_uv_scale = gl.GetUniformLocation(program, "u_uv_scale");
    u_uv_offset = gl.GetUniformLocation(program, "u_uv_offset");
    u_base = gl.GetUniformLocation(program, "u_base_color");
    u_has_tex = gl.GetUniformLocation(program, "u_has_texture");
    u_tex = gl.GetUniformLocation(program, "u_texture");
    u_sun = gl.GetUniformLocation(program, "u_to_sun_W");
    u_sun_color = gl.GetUniformLocation(program, "u_sun_color");
    u_ambient = gl.GetUniformLocation(program, "u_ambient");
    u_id = gl.GetUniformLocation(program, "u_instance_id");

    GLuint rbs[3];
    MakeFramebuffer(&static_fbo, static_rbs);
    MakeFramebuffer(&fbo, rbs);
    color_rb = rbs[0];
    id_rb = rbs[1];
    depth_rb = rbs[2];
    gl.Viewport(0, 0, w, h);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.Disable(GL_CULL_FACE);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    GLint major = 0, minor = 0;
    gl.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl.GetIntegerv(GL_MINOR_VERSION, &minor);
    has_copy_image = major > 4 || (major == 4 && minor >= 3);
    GLint extensions = 0;
    gl.GetIntegerv(GL_NUM_EXTENSIONS, &extensions);
    for (GLint i = 0; i < extensions && !has_copy_image; ++i) {
      const auto* name =
          reinterpret_cast<const char*>(gl.GetStringi(GL_EXTENSIONS, static_cast<GLuint>(i)));
      has_copy_image = name && std::string(name) == "GL_ARB_copy_image";
    }
  }

  // Colour (RGBA8), instance id (R16UI) and float depth, rendered to together.
  void MakeFramebuffer(GLuint* fb, GLuint rbs[3]) const {
    gl.GenFramebuffers(1, fb);
    gl.BindFramebuffer(GL_FRAMEBUFFER, *fb);
    gl.GenRenderbuffers(3, rbs);
    const GLenum formats[3] = {GL_RGBA8, GL_R16UI, GL_DEPTH_COMPONENT32F};
    const GLenum points[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_DEPTH_ATTACHMENT};
    for (int i = 0; i < 3; ++i) {
      gl.BindRenderbuffer(GL_RENDERBUFFER, rbs[i]);
      gl.RenderbufferStorage(GL_RENDERBUFFER, formats[i], width, height);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, points[i], GL_RENDERBUFFER, rbs[i]);
    }
    const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    gl.DrawBuffers(2, bufs);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("GL framebuffer incomplete");
    }
  }

  ~Impl() {
    ClearAssets();  // makes the context current
    gl.DeleteRenderbuffers(1, &color_rb);
    gl.DeleteRenderbuffers(1, &id_rb);
    gl.DeleteRenderbuffers(1, &depth_rb);
    gl.DeleteFramebuffers(1, &fbo);
    gl.DeleteRenderbuffers(3, static_rbs);
    gl.DeleteFramebuffers(1, &static_fbo);
    gl.DeleteProgram(program);
    gl.DeleteProgram(shadow_program);
  }

  void ClearAssets() {
    context->MakeCurrent();
    for (GpuAsset& a : assets) {
      for (GpuPrimitive& p : a.primitives) {
        gl.DeleteVertexArrays(1, &p.vao);
        gl.DeleteBuffers(1, &p.vbo);
        gl.DeleteBuffers(1, &p.ebo);
      }
    }
    if (!textures.empty())
      gl.DeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
    assets.clear();
    textures.clear();
    static_valid = false;
    static_items.clear();
  }

  int AddAsset(const Asset& asset) {
    context->MakeCurrent();
    const int tex_base = static_cast<int>(textures.size());
    for (const TextureImage& t : asset.textures) {
      GLuint tex = 0;
      gl.GenTextures(1, &tex);
      gl.BindTexture(GL_TEXTURE_2D, tex);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                    t.rgba.data());
      gl.GenerateMipmap(GL_TEXTURE_2D);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      textures.push_back(tex);
    }
    GpuAsset gpu;
    gpu.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    gpu.hi = -gpu.lo;
    for (const MeshPrimitive& p : asset.primitives) {
      for (std::size_t i = 0; i + 2 < p.positions.size(); i += 3) {
        const Eigen::Vector3d v(p.positions[i], p.positions[i + 1], p.positions[i + 2]);
        gpu.lo = gpu.lo.cwiseMin(v);
        gpu.hi = gpu.hi.cwiseMax(v);
      }
    }
    for (const MeshPrimitive& p : asset.primitives) {
      const std::size_t nv = p.positions.size() / 3;
      std::vector<float> interleaved(nv * 8);
      for (std::size_t i = 0; i < nv; ++i) {
        for (int c = 0; c < 3; ++c) {
          interleaved[8 * i + static_cast<std::size_t>(c)] =
              p.positions[3 * i + static_cast<std::size_t>(c)];
          interleaved[8 * i + 3 + static_cast<std::size_t>(c)] =
              p.normals[3 * i + static_cast<std::size_t>(c)];
        }
        interleaved[8 * i + 6] = p.uvs[2 * i];
        interleaved[8 * i + 7] = p.uvs[2 * i + 1];
      }
      GpuPrimitive g;
      gl.GenVertexArrays(1, &g.vao);
      gl.BindVertexArray(g.vao);
      gl.GenBuffers(1, &g.vbo);
      gl.BindBuffer(GL_ARRAY_BUFFER, g.vbo);
      gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(interleaved.size() * sizeof(float)),
                    interleaved.data(), GL_STATIC_DRAW);
      gl.GenBuffers(1, &g.ebo);
      gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
      gl.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                    static_cast<GLsizeiptr>(p.indices.size() * sizeof(std::uint32_t)),
                    p.indices.data(), GL_STATIC_DRAW);
      const GLsizei stride = 8 * sizeof(float);
      gl.EnableVertexAttribArray(0);
      gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
      gl.EnableVertexAttribArray(1);
      gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<void*>(3 * sizeof(float)));
      gl.EnableVertexAttribArray(2);
      gl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<void*>(6 * sizeof(float)));
      gl.BindVertexArray(0);
      g.index_count = static_cast<GLsizei>(p.indices.size());
      g.base_color = p.base_color;
      g.texture = p.texture < 0 ? -1 : tex_base + p.texture;
      gpu.primitives.push_back(g);
    }
    assets.push_back(std::move(gpu));
    return static_cast<int>(assets.size()) - 1;
  }

  // OpenGL projection from pinhole intrinsics (OpenCV pixel convention) with the image flipped
  // vertically so that the first row read back is the top image row.
  Eigen::Matrix4d Projection(const CameraIntrinsics& k, double n, double f) const {
    Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
    const double W = k.width;
    const double H = k.height;
    P(0, 0) = 2.0 * k.fx / W;
    P(0, 2) = 1.0 - 2.0 * (k.cx + 0.5) / W;
    P(1, 1) = -2.0 * k.fy / H;
    P(1, 2) = 1.0 - 2.0 * (k.cy + 0.5) / H;
    P(2, 2) = -(f + n) / (f - n);
    P(2, 3) = -2.0 * f * n / (f - n);
    P(3, 2) = -1.0;
    return P;
  }

  void Clear() {
    const GLfloat black[] = {0.0f, 0.0f, 0.0f, 1.0f};
    const GLuint zero[] = {0, 0, 0, 0};
    const GLfloat far_depth = 1.0f;
    gl.ClearBufferfv(GL_COLOR, 0, black);
    gl.ClearBufferuiv(GL_COLOR, 1, zero);
    gl.ClearBufferfv(GL_DEPTH, 0, &far_depth);
  }

  static bool SameItems(const std::vector<DrawItem>& a, const std::vector<DrawItem>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i].asset != b[i].asset || a[i].X_WA != b[i].X_WA || a[i].color != b[i].color ||
          a[i].uv_scale != b[i].uv_scale || a[i].uv_offset != b[i].uv_offset ||
          a[i].instance_id != b[i].instance_id) {
        return false;
      }
    }
    return true;
  }
  static bool SameLighting(const Lighting& a, const Lighting& b) {
    return a.sun_direction_W == b.sun_direction_W && a.sun_color == b.sun_color &&
           a.ambient == b.ambient;
  }

  // Copies colour and depth (and ids when wanted) of the static layer into the main framebuffer,
  // rows [band.begin, band.end) or all of them, exactly, leaving it bound for drawing. Without
  // ids the id attachment is left out of the following draws too (RGB-only blur sub-frames).
  void CopyStaticLayer(bool with_ids, const RowBand& band) {
    const int y0 = band.end >= 0 ? band.begin : 0;
    const int rows = band.end >= 0 ? band.end - band.begin : height;
    const GLenum only0[] = {GL_COLOR_ATTACHMENT0, GL_NONE};
    const GLenum both[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    if (has_copy_image) {
      // A plain memory copy (a blit is a textured draw in llvmpipe, ~1 ms even for a few rows).
      const GLuint dst[3] = {color_rb, id_rb, depth_rb};
      for (int i = 0; i < 3; ++i) {
        if (i == 1 && !with_ids) continue;
        gl.CopyImageSubData(static_rbs[i], GL_RENDERBUFFER, 0, 0, y0, 0, dst[i], GL_RENDERBUFFER, 0,
                            0, y0, 0, width, rows, 1);
      }
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
      gl.DrawBuffers(2, with_ids ? both : only0);
      return;
    }
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, static_fbo);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    const GLenum only1[] = {GL_NONE, GL_COLOR_ATTACHMENT1};
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.DrawBuffers(2, only0);
    gl.BlitFramebuffer(0, y0, width, y0 + rows, 0, y0, width, y0 + rows,
                       GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    if (with_ids) {
      gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
      gl.DrawBuffers(2, only1);
      gl.BlitFramebuffer(0, y0, width, y0 + rows, 0, y0, width, y0 + rows, GL_COLOR_BUFFER_BIT,
                         GL_NEAREST);
      gl.DrawBuffers(2, both);
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  }

  void Draw(const Eigen::Matrix4d& view_projection, const std::vector<DrawItem>& items,
            const Lighting& light) {
    const glm::mat4 vp = ToGlm(view_projection);
    gl.UseProgram(program);
    gl.UniformMatrix4fv(u_vp, 1, GL_FALSE, glm::value_ptr(vp));
    const Eigen::Vector3f to_sun = -light.sun_direction_W.normalized();
    gl.Uniform3f(u_sun, to_sun.x(), to_sun.y(), to_sun.z());
    gl.Uniform3f(u_sun_color, light.sun_color.x(), light.sun_color.y(), light.sun_color.z());
    gl.Uniform3f(u_ambient, light.ambient.x(), light.ambient.y(), light.ambient.z());
    gl.Uniform1i(u_tex, 0);
    gl.ActiveTexture(GL_TEXTURE0);
    for (const DrawItem& item : items) {
      SILBENCH_THROW_UNLESS(item.asset >= 0 && static_cast<std::size_t>(item.asset) < assets.size(),
                            "bad asset handle " + std::to_string(item.asset));
      const glm::mat4 model = ToGlm(item.X_WA);
      const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(model)));
      gl.UniformMatrix4fv(u_model, 1, GL_FALSE, glm::value_ptr(model));
      gl.UniformMatrix3fv(u_nm, 1, GL_FALSE, glm::value_ptr(normal_matrix));
      gl.Uniform2f(u_uv_scale, item.uv_scale.x(), item.uv_scale.y());
      gl.Uniform2f(u_uv_offset, item.uv_offset.x(), item.uv_offset.y());
      gl.Uniform1ui(u_id, item.instance_id);
      for (const GpuPrimitive& p : assets[static_cast<std::size_t>(item.asset)].primitives) {
        gl.Uniform4f(u_base, p.base_color[0] * item.color.x(), p.base_color[1] * item.color.y(),
                     p.base_color[2] * item.color.z(), p.base_color[3]);
        gl.Uniform1i(u_has_tex, p.texture >= 0 ? 1 : 0);
        if (p.texture >= 0)
          gl.BindTexture(GL_TEXTURE_2D, textures[static_cast<std::size_t>(p.texture)]);
        gl.BindVertexArray(p.vao);
        gl.DrawElements(GL_TRIANGLES, p.index_count, GL_UNSIGNED_INT, nullptr);
      }
    }
    gl.BindVertexArray(0);
  }

  // The casters' shadows over what is drawn: colour only (ids and depth stay), depth-tested
  // against the frame so that what stands in front of a shadow hides it. Back faces of the
  // flattened casters are culled: a convex caster darkens each shadow pixel once.
  void DrawShadows(const Eigen::Matrix4d& view_projection, const std::vector<DrawItem>& items,
                   const Lighting& light) {
    if (light.shadow_receivers.empty()) return;
    const Eigen::Vector3d l = light.sun_direction_W.cast<double>().normalized();
    const GLenum only0[] = {GL_COLOR_ATTACHMENT0, GL_NONE};
    gl.DrawBuffers(2, only0);
    gl.UseProgram(shadow_program);
    const glm::mat4 vp = ToGlm(view_projection);
    gl.UniformMatrix4fv(us_vp, 1, GL_FALSE, glm::value_ptr(vp));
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
      const glm::mat4 flatten = ToGlm(FlattenOnto(r.plane, l));
      gl.UniformMatrix4fv(us_shadow, 1, GL_FALSE, glm::value_ptr(flatten));
      gl.Uniform4f(us_plane, static_cast<float>(r.plane.x()), static_cast<float>(r.plane.y()),
                   static_cast<float>(r.plane.z()), static_cast<float>(r.plane.w()));
      float bounds[24] = {};
      for (std::size_t b = 0; b < r.bounds.size(); ++b) {
        for (int c = 0; c < 4; ++c)
          bounds[4 * b + static_cast<std::size_t>(c)] = static_cast<float>(r.bounds[b][c]);
      }
      gl.Uniform4fv(us_bounds, 6, bounds);
      gl.Uniform1i(us_count, static_cast<GLint>(r.bounds.size()));
      gl.Uniform3f(us_factor, factor.x(), factor.y(), factor.z());
      for (const DrawItem& item : items) {
        if (!item.casts_shadow || item.is_static) continue;
        const glm::mat4 model = ToGlm(item.X_WA);
        gl.UniformMatrix4fv(us_model, 1, GL_FALSE, glm::value_ptr(model));
        for (const GpuPrimitive& p : assets.at(static_cast<std::size_t>(item.asset)).primitives) {
          gl.BindVertexArray(p.vao);
          gl.DrawElements(GL_TRIANGLES, p.index_count, GL_UNSIGNED_INT, nullptr);
        }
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

  RowBand DynamicRows(const CameraModel& camera, double n, const std::vector<DrawItem>& items,
                      const Lighting& light) {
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
      // Its shadow on each receiver: the box flattened along the sun (a parallel projection, so
      // the hull of the flattened corners holds the flattened item), cut to the receiver's
      // bounds as the shadow shader's clip distances cut it.
      for (const ShadowReceiver& r : light.shadow_receivers) {
        if (std::abs(r.plane.head<3>().dot(l)) < 1e-6) continue;
        const Eigen::Matrix4d flatten = FlattenOnto(r.plane, l);
        std::vector<Eigen::Vector3d> flat;
        for (const Eigen::Vector4d& c : corners) {
          const Eigen::Vector4d q = flatten * c;
          flat.push_back(q.head<3>() / q.w());
        }
        std::vector<Eigen::Vector3d> region = HullOnPlane(flat, r.plane.head<3>());
        for (const Eigen::Vector4d& bound : r.bounds) region = ClipToHalfSpace(region, bound);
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

  // Rows [y0, y0 + rows) of the colour attachment into the same rows of *rgb. Read as RGBA (the
  // attachment's own layout: a plain copy in llvmpipe, where GL_RGB goes through a per-pixel
  // format conversion that cost more than the read) and packed here.
  void ReadRgb(int y0, int rows, ImageRgb8* rgb) {
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(rows);
    rgba_buffer.resize(4 * n);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.ReadPixels(0, y0, width, rows, GL_RGBA, GL_UNSIGNED_BYTE, rgba_buffer.data());
    const std::uint8_t* src = rgba_buffer.data();
    std::uint8_t* dst = &rgb->data[rgb->Index(0, y0)];
    for (std::size_t i = 0; i < n; ++i) {
      dst[3 * i] = src[4 * i];
      dst[3 * i + 1] = src[4 * i + 1];
      dst[3 * i + 2] = src[4 * i + 2];
    }
  }

  // With `acc` (a band, RGB only): the band's RGBA values are added into *acc instead of read.
  RowBand Render(const CameraModel& camera, double n, double f, const std::vector<DrawItem>& items,
                 const Lighting& light, const RenderRequest& req, RenderOutput* out,
                 std::vector<std::uint16_t>* acc = nullptr) {
    SILBENCH_THROW_UNLESS(camera.intrinsics.width == width && camera.intrinsics.height == height,
                          "camera size differs from the renderer's");
    bool band = req.rows.end >= 0;
    SILBENCH_THROW_UNLESS(acc == nullptr || (band && req.rgb && !req.depth && !req.ids &&
                                             !req.whole_if_static_redrawn),
                          "accumulating renders an RGB band only");
    if (band) {
      SILBENCH_THROW_UNLESS(
          req.rows.begin >= 0 && req.rows.begin <= req.rows.end && req.rows.end <= height,
          "a row band lies inside the image");
      SILBENCH_THROW_UNLESS(
          (!req.rgb || acc != nullptr ||
           (out->rgb.width == width && out->rgb.height == height && out->rgb.channels == 3)) &&
              (!req.depth || (out->depth.width == width && out->depth.height == height)) &&
              (!req.ids || (out->ids.width == width && out->ids.height == height)),
          "a row band renders into full-size images");
    }
    context->MakeCurrent();
    // GL eye frame (x right, y up, z back) from the OpenCV camera frame.
    Eigen::Matrix4d eye_from_camera = Eigen::Matrix4d::Identity();
    eye_from_camera(1, 1) = -1.0;
    eye_from_camera(2, 2) = -1.0;
    const Eigen::Matrix4d view = eye_from_camera * camera.X_WC.inverse().matrix();
    const Eigen::Matrix4d vp = Projection(camera.intrinsics, n, f) * view;

    std::vector<DrawItem> statics;
    std::vector<DrawItem> dynamics;
    for (const DrawItem& item : items) (item.is_static ? statics : dynamics).push_back(item);
    const bool redraw_static = !statics.empty() && (!static_valid || vp != static_vp ||
                                                    !SameItems(statics, static_items) ||
                                                    !SameLighting(light, static_lighting));
    if (band && redraw_static && req.whole_if_static_redrawn) band = false;
    const RowBand rows = band ? req.rows : RowBand{0, height};
    if (rows.begin == rows.end) return rows;
    if (redraw_static) {
      gl.Disable(GL_SCISSOR_TEST);  // the cached layer is always whole
      gl.BindFramebuffer(GL_FRAMEBUFFER, static_fbo);
      Clear();
      Draw(vp, statics, light);
      static_valid = true;
      static_vp = vp;
      static_items = statics;
      static_lighting = light;
    }
    if (band) {
      // Image row r is framebuffer row r (the projection flips the image).
      gl.Enable(GL_SCISSOR_TEST);
      gl.Scissor(0, rows.begin, width, rows.end - rows.begin);
    }
    if (statics.empty()) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
      Clear();
    } else {
      CopyStaticLayer(req.ids, band ? rows : RowBand{});
    }
    Draw(vp, dynamics, light);
    if (req.rgb) DrawShadows(vp, dynamics, light);
    const GLenum both[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    gl.DrawBuffers(2, both);
    if (band) gl.Disable(GL_SCISSOR_TEST);

    const int count = rows.end - rows.begin;
    const std::size_t first =
        static_cast<std::size_t>(rows.begin) * static_cast<std::size_t>(width);
    const std::size_t pixels = static_cast<std::size_t>(count) * static_cast<std::size_t>(width);
    if (acc != nullptr) {
      SILBENCH_THROW_UNLESS(acc->size() == 4 * pixels, "the accumulator holds the band's RGBA");
      rgba_buffer.resize(4 * pixels);
      gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
      gl.ReadPixels(0, rows.begin, width, count, GL_RGBA, GL_UNSIGNED_BYTE, rgba_buffer.data());
      const std::uint8_t* src = rgba_buffer.data();
      std::uint16_t* sum = acc->data();
      for (std::size_t i = 0; i < 4 * pixels; ++i) {
        sum[i] = static_cast<std::uint16_t>(sum[i] + src[i]);
      }
    } else if (req.rgb) {
      if (out->rgb.width != width || out->rgb.height != height || out->rgb.channels != 3) {
        out->rgb = ImageRgb8(width, height, 3);
      }
      ReadRgb(rows.begin, count, &out->rgb);
    }
    if (req.ids) {
      if (out->ids.width != width || out->ids.height != height)
        out->ids = IdImage(width, height, 1);
      gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
      gl.ReadPixels(0, rows.begin, width, count, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
                    out->ids.data.data() + first);
    }
    if (req.depth) {
      if (out->depth.width != width || out->depth.height != height) {
        out->depth = DepthImage(width, height, 1);
      }
      depth_buffer.resize(pixels);
      gl.ReadPixels(0, rows.begin, width, count, GL_DEPTH_COMPONENT, GL_FLOAT, depth_buffer.data());
      // Window depth d in [0, 1] to camera z: z = f n / (f - d (f - n)); the far plane (d = 1)
      // means nothing was drawn. Float is exact to microns here, and vectorises.
      const auto fn = static_cast<float>(f * n);
      const auto ff = static_cast<float>(f);
      const auto span = static_cast<float>(f - n);
      const float* src = depth_buffer.data();
      float* dst = out->depth.data.data() + first;
      for (std::size_t i = 0; i < pixels; ++i) {
        const float d = src[i];
        const float z = fn / (ff - d * span);
        dst[i] = d < 1.0f ? z : 0.0f;
      }
    }
    const GLenum err = gl.GetError();
    SILBENCH_THROW_UNLESS(err == GL_NO_ERROR, "GL error " + std::to_string(err));
    return rows;
  }
};

Renderer::Renderer(int width, int height, GlBackend backend)
    : impl_(std::make_unique<Impl>(width, height, backend)) {}
Renderer::~Renderer() = default;
int Renderer::AddAsset(const Asset& asset) { return impl_->AddAsset(asset); }
void Renderer::ClearAssets() { impl_->ClearAssets(); }
RowBand Renderer::Render(const CameraModel& camera, double near, double far,
                         const std::vector<DrawItem>& items, const Lighting& lighting,
                         const RenderRequest& request, RenderOutput* out) {
  return impl_->Render(camera, near, far, items, lighting, request, out);
}
void Renderer::RenderAccumulate(const CameraModel& camera, double near, double far,
                                const std::vector<DrawItem>& items, const Lighting& lighting,
                                const RowBand& rows, std::vector<std::uint16_t>* rgba_sum) {
  impl_->Render(camera, near, far, items, lighting, RenderRequest{true, false, false, rows},
                nullptr, rgba_sum);
}
RowBand Renderer::DynamicRows(const CameraModel& camera, double near,
                              const std::vector<DrawItem>& items, const Lighting& lighting) const {
  return impl_->DynamicRows(camera, near, items, lighting);
}
std::string Renderer::Description() const {
  impl_->context->MakeCurrent();  // glGetString answers for the current context
  return impl_->context->Description();
}
int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }

}  // namespace silbench::sim::render
