#include "gpu_asset.h"

#include <cstdint>
#include <limits>

#include "lit_programs.h"

namespace silbench::sim::render {

std::array<Eigen::Vector4d, 8> BoundsCorners(const GpuAsset& a) {
  std::array<Eigen::Vector4d, 8> c;
  for (int i = 0; i < 8; ++i) {
    c[static_cast<std::size_t>(i)] =
        Eigen::Vector4d((i & 1) ? a.hi.x() : a.lo.x(), (i & 2) ? a.hi.y() : a.lo.y(),
                        (i & 4) ? a.hi.z() : a.lo.z(), 1.0);
  }
  return c;
}

bool OutsideClipVolume(const std::array<Eigen::Vector4d, 8>& q) {
  for (int axis = 0; axis < 3; ++axis) {
    bool below = true, above = true;
    for (const Eigen::Vector4d& p : q) {
      below = below && p[axis] < -p.w();
      above = above && p[axis] > p.w();
    }
    if (below || above) return true;
  }
  return false;
}

Eigen::Matrix4d RowBandClip(int height, int begin, int end) {
  constexpr double kMarginRows = 2.0;
  const double h = static_cast<double>(height);
  const double lo = 2.0 * (begin - kMarginRows) / h - 1.0;  // window y -> NDC y
  const double hi = 2.0 * (end + kMarginRows) / h - 1.0;
  const double centre = 0.5 * (hi + lo), half = 0.5 * (hi - lo);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(1, 1) = 1.0 / half;
  m(1, 3) = -centre / half;
  return m;
}

GpuAsset UploadAsset(const GlApi& gl, const Asset& asset, std::vector<GLuint>* textures,
                     GLuint instance_buffer) {
  const int tex_base = static_cast<int>(textures->size());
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
    textures->push_back(tex);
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
    EnableInstanceAttributes(gl);  // pointed at the renderer's instance buffer, again per draw
    PointInstanceAttributes(gl, instance_buffer, 0);
    gl.BindVertexArray(0);
    g.index_count = static_cast<GLsizei>(p.indices.size());
    g.base_color = p.base_color;
    g.texture = p.texture < 0 ? -1 : tex_base + p.texture;
    g.relief_texture = p.relief_texture < 0 ? -1 : tex_base + p.relief_texture;
    g.relief_height = p.relief_height;
    g.specular = p.specular;
    g.shininess = p.shininess;
    gpu.primitives.push_back(g);
  }
  return gpu;
}

}  // namespace silbench::sim::render
