#include "silbench/sim/render/renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <stdexcept>
#include <utility>

#include "gl_api.h"
#include "gl_program.h"
#include "gpu_asset.h"
#include "lit_programs.h"
#include "shadows.h"
#include "silbench/core/errors.h"
#include "silbench/sim/render/gl_context.h"

namespace silbench::sim::render {

struct Renderer::Impl {
  int width;
  int height;
  std::unique_ptr<GlContext> context;
  GlApi gl;             // the context's entry points
  ProgramSlots plain;   // per-vertex lighting: everything but relief and gloss
  ProgramSlots relief;  // per-pixel lighting: primitives with relief or gloss
  ShadowPass shadows;
  GLuint instance_buffer = 0;           // the items' per-instance attributes of a draw
  std::vector<InstanceData> instances;  // what it holds
  GLuint fbo = 0;
  GLuint color_rb = 0;
  GLuint id_rb = 0;
  GLuint depth_rb = 0;
  std::vector<GpuAsset> assets;
  std::vector<GLuint> textures;
  Eigen::Vector3f eye_W = Eigen::Vector3f::Zero();  // the camera being drawn (highlights)
  std::vector<float> depth_buffer;
  std::vector<std::uint8_t> rgba_buffer;  // colour read-backs (ReadRgb)

  // The static layer: an FBO like the main one, and what it was drawn with.
  GLuint static_fbo = 0;
  GLuint static_rbs[3] = {0, 0, 0};
  bool static_valid = false;
  RenderOutput static_copy;  // StaticLayer's read-back
  bool static_copy_valid = false;
  double static_copy_near = 0.0, static_copy_far = 0.0;
  bool has_copy_image = false;  // glCopyImageSubData (GL 4.3 / ARB_copy_image)
  Eigen::Matrix4d static_vp = Eigen::Matrix4d::Zero();
  Lighting static_lighting;
  std::vector<DrawItem> static_items;

  Impl(int w, int h, GlBackend backend)
      : width(w), height(h), context(CreateGlContext(backend)), gl(LoadGlApi(*context)) {
    plain = PlainProgram(gl);
    relief = ReliefProgram(gl);
    gl.GenBuffers(1, &instance_buffer);
    gl.BindBuffer(GL_ARRAY_BUFFER, instance_buffer);
    gl.BufferData(GL_ARRAY_BUFFER, sizeof(InstanceData), nullptr, GL_STREAM_DRAW);
    shadows = ShadowPass(gl);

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
    gl.DeleteBuffers(1, &instance_buffer);
    gl.DeleteProgram(plain.id);
    gl.DeleteProgram(relief.id);
    gl.DeleteProgram(shadows.program());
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
    assets.push_back(UploadAsset(gl, asset, &textures, instance_buffer));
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

  // The frame's uniforms (projection, sun, texture units) of program `p`, made current.
  void UseFrame(const ProgramSlots& p, const glm::mat4& vp, const Lighting& light) const {
    gl.UseProgram(p.id);
    gl.UniformMatrix4fv(p.vp, 1, GL_FALSE, glm::value_ptr(vp));
    const Eigen::Vector3f to_sun = -light.sun_direction_W.normalized();
    gl.Uniform3f(p.sun, to_sun.x(), to_sun.y(), to_sun.z());
    gl.Uniform3f(p.sun_color, light.sun_color.x(), light.sun_color.y(), light.sun_color.z());
    gl.Uniform3f(p.ambient, light.ambient.x(), light.ambient.y(), light.ambient.z());
    gl.Uniform1i(p.tex, 0);
    if (p.relief >= 0) gl.Uniform1i(p.relief, 1);
    if (p.eye >= 0) gl.Uniform3f(p.eye, eye_W.x(), eye_W.y(), eye_W.z());
  }

  // Whether the item's bounds lie wholly outside one plane of the view volume (clip space): GL
  // would clip all of its triangles, so skipping it changes no pixel and saves their vertices.
  bool OutsideView(const Eigen::Matrix4d& view_projection, const DrawItem& item) const {
    const GpuAsset& a = assets[static_cast<std::size_t>(item.asset)];
    if (!(a.lo.x() <= a.hi.x())) return true;  // no vertices
    const Eigen::Matrix4d M = view_projection * item.X_WA;
    std::array<Eigen::Vector4d, 8> q = BoundsCorners(a);
    for (Eigen::Vector4d& p : q) p = M * p;
    return OutsideClipVolume(q);
  }

  // A run of items drawn as instances of one primitive: instances [first, first + count).
  struct Batch {
    const GpuPrimitive* primitive = nullptr;
    std::size_t first = 0, count = 0;
  };

  static InstanceData Instance(const DrawItem& item, const GpuPrimitive& p) {
    InstanceData d{};
    const glm::mat4 model = ToGlm(item.X_WA);
    const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(model)));
    const float* m = glm::value_ptr(model);
    const float* nm = glm::value_ptr(normal_matrix);
    std::copy(m, m + 16, d.model);
    std::copy(nm, nm + 9, d.normal_matrix);
    d.base_color[0] = p.base_color[0] * item.color.x();
    d.base_color[1] = p.base_color[1] * item.color.y();
    d.base_color[2] = p.base_color[2] * item.color.z();
    d.base_color[3] = p.base_color[3];
    d.uv[0] = item.uv_scale.x();
    d.uv[1] = item.uv_scale.y();
    d.uv[2] = item.uv_offset.x();
    d.uv[3] = item.uv_offset.y();
    d.id = item.instance_id;
    return d;
  }

  // The items in the view as batches, in their order: consecutive items of one single-primitive
  // asset share a batch (a multi-primitive asset's items draw one by one, primitive by primitive,
  // as before); their instances in *instances. `cull`: the clip volume items are tested against
  // (the view's, or a row band's: RowBandClip).
  std::vector<Batch> Batches(const Eigen::Matrix4d& cull, const std::vector<DrawItem>& items) {
    std::vector<Batch> batches;
    instances.clear();
    int last_asset = -1;
    for (const DrawItem& item : items) {
      SILBENCH_THROW_UNLESS(item.asset >= 0 && static_cast<std::size_t>(item.asset) < assets.size(),
                            "bad asset handle " + std::to_string(item.asset));
      if (OutsideView(cull, item)) continue;
      const GpuAsset& a = assets[static_cast<std::size_t>(item.asset)];
      if (a.primitives.size() == 1 && item.asset == last_asset) {
        instances.push_back(Instance(item, a.primitives.front()));
        ++batches.back().count;
        continue;
      }
      for (const GpuPrimitive& p : a.primitives) {
        batches.push_back({&p, instances.size(), 1});
        instances.push_back(Instance(item, p));
      }
      last_asset = a.primitives.size() == 1 ? item.asset : -1;
    }
    return batches;
  }

  void Draw(const Eigen::Matrix4d& view_projection, const std::vector<DrawItem>& items,
            const Lighting& light, const Eigen::Matrix4d& cull) {
    const std::vector<Batch> batches = Batches(cull, items);
    if (batches.empty()) return;
    gl.BindBuffer(GL_ARRAY_BUFFER, instance_buffer);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances.size() * sizeof(InstanceData)),
                  instances.data(), GL_STREAM_DRAW);
    const glm::mat4 vp = ToGlm(view_projection);
    UseFrame(plain, vp, light);
    gl.ActiveTexture(GL_TEXTURE0);
    const ProgramSlots* current = &plain;
    bool relief_frame_set = false;
    for (const Batch& b : batches) {
      const GpuPrimitive& p = *b.primitive;
      const ProgramSlots* want = p.per_pixel() ? &relief : &plain;
      if (want != current) {
        if (want == &relief && !relief_frame_set) {
          UseFrame(relief, vp, light);
          relief_frame_set = true;
        } else {
          gl.UseProgram(want->id);
        }
        current = want;
      }
      gl.Uniform1i(current->has_tex, p.texture >= 0 ? 1 : 0);
      if (p.texture >= 0)
        gl.BindTexture(GL_TEXTURE_2D, textures[static_cast<std::size_t>(p.texture)]);
      if (current == &relief) {
        gl.Uniform1i(relief.has_relief, p.relief_texture >= 0 ? 1 : 0);
        gl.Uniform1f(relief.relief_height, p.relief_height);
        gl.Uniform1f(relief.specular, p.specular);
        gl.Uniform1f(relief.shininess, p.shininess);
        if (p.relief_texture >= 0) {
          gl.ActiveTexture(GL_TEXTURE1);
          gl.BindTexture(GL_TEXTURE_2D, textures[static_cast<std::size_t>(p.relief_texture)]);
          gl.ActiveTexture(GL_TEXTURE0);
        }
      }
      gl.BindVertexArray(p.vao);
      PointInstanceAttributes(gl, instance_buffer, b.first);
      gl.DrawElementsInstanced(GL_TRIANGLES, p.index_count, GL_UNSIGNED_INT, nullptr,
                               static_cast<GLsizei>(b.count));
    }
    gl.BindVertexArray(0);
  }

  RowBand DynamicRows(const CameraModel& camera, double n, const std::vector<DrawItem>& items,
                      const Lighting& light) const {
    return DynamicRowsOf(camera, n, items, light, assets, height);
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

  // The request's preconditions: an accumulation renders an RGB band only; a band lies inside
  // the image and renders into full-size images.
  void CheckRequest(const RenderRequest& req, const RenderOutput* out,
                    const std::vector<std::uint16_t>* acc) const {
    const bool band = req.rows.end >= 0;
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
  }

  // World -> GL clip coordinates for `camera`, near and far planes n and f (metres).
  Eigen::Matrix4d ViewProjection(const CameraModel& camera, double n, double f) const {
    // GL eye frame (x right, y up, z back) from the OpenCV camera frame.
    Eigen::Matrix4d eye_from_camera = Eigen::Matrix4d::Identity();
    eye_from_camera(1, 1) = -1.0;
    eye_from_camera(2, 2) = -1.0;
    const Eigen::Matrix4d view = eye_from_camera * camera.X_WC.inverse().matrix();
    return Projection(camera.intrinsics, n, f) * view;
  }

  // Draws the static items into the cached layer (always whole) and keeps what it was drawn with.
  void RedrawStaticLayer(const Eigen::Matrix4d& vp, const std::vector<DrawItem>& statics,
                         const Lighting& light) {
    gl.Disable(GL_SCISSOR_TEST);  // the cached layer is always whole
    gl.BindFramebuffer(GL_FRAMEBUFFER, static_fbo);
    Clear();
    Draw(vp, statics, light, vp);
    static_valid = true;
    static_copy_valid = false;
    static_vp = vp;
    static_items = statics;
    static_lighting = light;
  }

  // The frame in the main framebuffer: the static layer copied (a cleared frame without one), the
  // moving items drawn over it and, for colour, their shadows; with `band`, only `rows`.
  void DrawFrame(const Eigen::Matrix4d& vp, bool has_statics, const std::vector<DrawItem>& dynamics,
                 const Lighting& light, const RenderRequest& req, bool band, const RowBand& rows) {
    // Only the band's rows are drawn, so what cannot reach them is left out as what lies
    // outside the view is.
    const Eigen::Matrix4d cull = band ? RowBandClip(height, rows.begin, rows.end) * vp : vp;
    if (band) {
      // Image row r is framebuffer row r (the projection flips the image).
      gl.Enable(GL_SCISSOR_TEST);
      gl.Scissor(0, rows.begin, width, rows.end - rows.begin);
    }
    if (!has_statics) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
      Clear();
    } else {
      CopyStaticLayer(req.ids, band ? rows : RowBand{});
    }
    Draw(vp, dynamics, light, cull);
    if (req.rgb) shadows.Draw(gl, vp, cull, dynamics, light, assets, instance_buffer);
    const GLenum both[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    gl.DrawBuffers(2, both);
    if (band) gl.Disable(GL_SCISSOR_TEST);
  }

  // Reads `rows` of what the request names into *out (with `acc`: adds their RGBA into *acc);
  // depth is linearised with the near and far planes n and f.
  void ReadBack(const RowBand& rows, double n, double f, const RenderRequest& req,
                RenderOutput* out, std::vector<std::uint16_t>* acc) {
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
  }

  const RenderOutput& StaticLayer(double n, double f) {
    if (!static_valid) {
      static_copy = RenderOutput{};
      return static_copy;
    }
    if (static_copy_valid && static_copy_near == n && static_copy_far == f) return static_copy;
    context->MakeCurrent();
    gl.BindFramebuffer(GL_FRAMEBUFFER, static_fbo);
    ReadBack({0, height}, n, f, RenderRequest{true, true, false, {}}, &static_copy, nullptr);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    static_copy_valid = true;
    static_copy_near = n;
    static_copy_far = f;
    return static_copy;
  }

  // With `acc` (a band, RGB only): the band's RGBA values are added into *acc instead of read.
  RowBand Render(const CameraModel& camera, double n, double f, const std::vector<DrawItem>& items,
                 const Lighting& light, const RenderRequest& req, RenderOutput* out,
                 std::vector<std::uint16_t>* acc = nullptr) {
    SILBENCH_THROW_UNLESS(camera.intrinsics.width == width && camera.intrinsics.height == height,
                          "camera size differs from the renderer's");
    bool band = req.rows.end >= 0;
    CheckRequest(req, out, acc);
    context->MakeCurrent();
    const Eigen::Matrix4d vp = ViewProjection(camera, n, f);
    eye_W = camera.X_WC.translation().cast<float>();

    std::vector<DrawItem> statics;
    std::vector<DrawItem> dynamics;
    for (const DrawItem& item : items) (item.is_static ? statics : dynamics).push_back(item);
    const bool redraw_static = !statics.empty() && (!static_valid || vp != static_vp ||
                                                    !SameItems(statics, static_items) ||
                                                    !SameLighting(light, static_lighting));
    if (band && redraw_static && req.whole_if_static_redrawn) band = false;
    const RowBand rows = band ? req.rows : RowBand{0, height};
    if (rows.begin == rows.end) return rows;
    if (redraw_static) RedrawStaticLayer(vp, statics, light);
    DrawFrame(vp, !statics.empty(), dynamics, light, req, band, rows);
    ReadBack(rows, n, f, req, out, acc);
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
const RenderOutput& Renderer::StaticLayer(double near, double far) {
  return impl_->StaticLayer(near, far);
}
std::string Renderer::Description() const {
  impl_->context->MakeCurrent();  // glGetString answers for the current context
  return impl_->context->Description();
}
int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }

}  // namespace silbench::sim::render
