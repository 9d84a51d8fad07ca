#include "silbench/sim/render/gltf_asset.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "gltf_validation.h"
#include "silbench/core/errors.h"

namespace silbench::sim::render {
namespace {

namespace fs = std::filesystem;

struct AccessorView {
  const unsigned char* data = nullptr;
  std::size_t count = 0;
  std::size_t stride = 0;
  int component_type = 0;
  int type = 0;
};

std::size_t ComponentSize(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

std::size_t ComponentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;
  }
}

AccessorView View(const std::string& path, const tinygltf::Model& m, int index,
                  const std::string& key) {
  if (index < 0 || static_cast<std::size_t>(index) >= m.accessors.size()) {
    FailGltf(path, key, "accessor index " + std::to_string(index) + " out of range");
  }
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(index)];
  const std::string akey = "accessors[" + std::to_string(index) + "]";
  if (a.sparse.isSparse) FailGltf(path, akey, "sparse accessors are not supported");
  if (a.bufferView < 0 || static_cast<std::size_t>(a.bufferView) >= m.bufferViews.size()) {
    FailGltf(path, akey + ".bufferView", "missing or out of range");
  }
  const tinygltf::BufferView& bv = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= m.buffers.size()) {
    FailGltf(path, "bufferViews[" + std::to_string(a.bufferView) + "].buffer", "out of range");
  }
  const tinygltf::Buffer& buf = m.buffers[static_cast<std::size_t>(bv.buffer)];
  const std::size_t csize = ComponentSize(a.componentType);
  const std::size_t ccount = ComponentCount(a.type);
  if (csize == 0 || ccount == 0) FailGltf(path, akey, "unsupported componentType or type");
  const std::size_t elem = csize * ccount;
  const std::size_t stride = bv.byteStride == 0 ? elem : bv.byteStride;
  if (stride < elem) FailGltf(path, akey, "byteStride smaller than the element");
  if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset) {
    FailGltf(path, "bufferViews[" + std::to_string(a.bufferView) + "]",
             "extends past the end of its buffer");
  }
  if (a.count > 0) {
    const std::size_t need = a.byteOffset + stride * (a.count - 1) + elem;
    if (a.byteOffset > bv.byteLength || need > bv.byteLength ||
        (a.count - 1) > bv.byteLength / stride) {
      FailGltf(path, akey,
               "count " + std::to_string(a.count) + " extends past the end of its bufferView");
    }
  }
  AccessorView v;
  v.data = buf.data.data() + bv.byteOffset + a.byteOffset;
  v.count = a.count;
  v.stride = stride;
  v.component_type = a.componentType;
  v.type = a.type;
  return v;
}

std::vector<float> ReadFloats(const std::string& path, const AccessorView& v, int want_type,
                              const std::string& key) {
  if (v.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT || v.type != want_type) {
    FailGltf(path, key,
             "expected float " + std::string(want_type == TINYGLTF_TYPE_VEC3 ? "VEC3" : "VEC2"));
  }
  const std::size_t n = ComponentCount(want_type);
  std::vector<float> out(v.count * n);
  for (std::size_t i = 0; i < v.count; ++i) {
    std::memcpy(&out[i * n], v.data + i * v.stride, n * sizeof(float));
  }
  for (float f : out) {
    if (!std::isfinite(f)) FailGltf(path, key, "contains a non-finite value");
  }
  return out;
}

Eigen::Matrix4d NodeMatrix(const tinygltf::Node& n) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) M(r, c) = n.matrix[static_cast<std::size_t>(c * 4 + r)];
    return M;
  }
  Eigen::Affine3d X = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3)
    X.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4) {
    X.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2])
                 .normalized());
  }
  if (n.scale.size() == 3) X.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
  return X.matrix();
}

// Metres: an asset is a bench-sized object; far larger coordinates lose float precision.
constexpr double kMaxCoordinate = 1e4;

class Flattener {
 public:
  Flattener(const std::string& path, const tinygltf::Model& m, const GltfLimits& limits, Asset* out)
      : path_(path), m_(m), limits_(limits), out_(out) {}

  void Node(int index, const Eigen::Matrix4d& parent, int depth) {
    if (index < 0 || static_cast<std::size_t>(index) >= m_.nodes.size()) {
      FailGltf(path_, "nodes", "node index " + std::to_string(index) + " out of range");
    }
    if (depth > 32) FailGltf(path_, "nodes", "node hierarchy deeper than 32 (a cycle?)");
    const tinygltf::Node& n = m_.nodes[static_cast<std::size_t>(index)];
    const Eigen::Matrix4d M = parent * NodeMatrix(n);
    const std::string key = "nodes[" + std::to_string(index) + "]";
    if (!M.allFinite()) FailGltf(path_, key, "non-finite transform");
    const double det = M.topLeftCorner<3, 3>().determinant();
    if (n.mesh >= 0 && !(std::abs(det) >= 1e-18)) {
      FailGltf(path_, key,
               "singular transform (a zero scale?): determinant " + std::to_string(det));
    }
    if (n.mesh >= 0) Mesh(n.mesh, M);
    for (int child : n.children) Node(child, M, depth + 1);
  }

 private:
  void Mesh(int index, const Eigen::Matrix4d& M) {
    if (static_cast<std::size_t>(index) >= m_.meshes.size()) {
      FailGltf(path_, "meshes", "mesh index " + std::to_string(index) + " out of range");
    }
    const tinygltf::Mesh& mesh = m_.meshes[static_cast<std::size_t>(index)];
    const Eigen::Matrix3d N = M.topLeftCorner<3, 3>().inverse().transpose();
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      const std::string key =
          "meshes[" + std::to_string(index) + "].primitives[" + std::to_string(p) + "]";
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1)
        FailGltf(path_, key + ".mode", "only triangles are supported");
      auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) FailGltf(path_, key, "has no POSITION attribute");
      MeshPrimitive out;
      const std::vector<float> pos =
          ReadFloats(path_, View(path_, m_, pos_it->second, key + ".POSITION"), TINYGLTF_TYPE_VEC3,
                     key + ".POSITION");
      const std::size_t nv = pos.size() / 3;
      vertices_ += nv;
      if (vertices_ > limits_.max_vertices) FailGltf(path_, key, "too many vertices");
      std::vector<float> nrm;
      if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
        nrm = ReadFloats(path_, View(path_, m_, it->second, key + ".NORMAL"), TINYGLTF_TYPE_VEC3,
                         key + ".NORMAL");
        if (nrm.size() != pos.size())
          FailGltf(path_, key + ".NORMAL", "count differs from POSITION");
      }
      std::vector<float> uv(nv * 2, 0.0f);
      if (auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end()) {
        uv = ReadFloats(path_, View(path_, m_, it->second, key + ".TEXCOORD_0"), TINYGLTF_TYPE_VEC2,
                        key + ".TEXCOORD_0");
        if (uv.size() != nv * 2)
          FailGltf(path_, key + ".TEXCOORD_0", "count differs from POSITION");
      }
      if (prim.indices >= 0) {
        const AccessorView iv = View(path_, m_, prim.indices, key + ".indices");
        if (iv.type != TINYGLTF_TYPE_SCALAR) FailGltf(path_, key + ".indices", "must be SCALAR");
        out.indices.resize(iv.count);
        for (std::size_t i = 0; i < iv.count; ++i) {
          const unsigned char* d = iv.data + i * iv.stride;
          std::uint32_t v = 0;
          switch (iv.component_type) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
              v = d[0];
              break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
              std::uint16_t s;
              std::memcpy(&s, d, 2);
              v = s;
              break;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
              std::memcpy(&v, d, 4);
              break;
            default:
              FailGltf(path_, key + ".indices", "must be unsigned byte, short or int");
          }
          if (v >= nv)
            FailGltf(path_, key + ".indices",
                     "index " + std::to_string(v) + " >= vertex count " + std::to_string(nv));
          out.indices[i] = v;
        }
      } else {
        out.indices.resize(nv);
        for (std::size_t i = 0; i < nv; ++i) out.indices[i] = static_cast<std::uint32_t>(i);
      }
      if (out.indices.size() % 3 != 0)
        FailGltf(path_, key + ".indices", "count is not a multiple of 3");
      triangles_ += out.indices.size() / 3;
      if (triangles_ > limits_.max_triangles) FailGltf(path_, key, "too many triangles");
      if (nrm.empty()) nrm = FlatNormals(pos, out.indices);
      out.positions.resize(pos.size());
      out.normals.resize(pos.size());
      for (std::size_t i = 0; i < nv; ++i) {
        const Eigen::Vector4d p =
            M * Eigen::Vector4d(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0);
        Eigen::Vector3d q = N * Eigen::Vector3d(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
        if (q.norm() > 1e-12) q.normalize();
        if (!(p.head<3>().cwiseAbs().maxCoeff() <= kMaxCoordinate)) {
          FailGltf(path_, key + ".POSITION",
                   "vertex " + std::to_string(i) + " lies beyond " +
                       std::to_string(kMaxCoordinate) +
                       " m of the asset's origin after its node transforms (a huge scale?)");
        }
        for (int c = 0; c < 3; ++c) {
          out.positions[3 * i + static_cast<std::size_t>(c)] = static_cast<float>(p[c]);
          out.normals[3 * i + static_cast<std::size_t>(c)] = static_cast<float>(q[c]);
        }
      }
      out.uvs = std::move(uv);
      Material(prim.material, key, &out);
      out_->primitives.push_back(std::move(out));
    }
  }

  static std::vector<float> FlatNormals(const std::vector<float>& pos,
                                        const std::vector<std::uint32_t>& idx) {
    std::vector<float> n(pos.size(), 0.0f);
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
      const auto P = [&](std::uint32_t i) {
        return Eigen::Vector3f(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
      };
      const Eigen::Vector3f f = (P(idx[t + 1]) - P(idx[t])).cross(P(idx[t + 2]) - P(idx[t]));
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c)
          n[3 * idx[t + static_cast<std::size_t>(k)] + static_cast<std::size_t>(c)] += f[c];
    }
    return n;
  }

  void Material(int index, const std::string& key, MeshPrimitive* out) {
    if (index < 0) return;
    if (static_cast<std::size_t>(index) >= m_.materials.size())
      FailGltf(path_, key + ".material", "out of range");
    const tinygltf::Material& mat = m_.materials[static_cast<std::size_t>(index)];
    const auto& f = mat.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4) {
      for (int c = 0; c < 4; ++c) {
        const double v = f[static_cast<std::size_t>(c)];
        if (!std::isfinite(v) || v < 0.0 || v > 1.0) {
          FailGltf(path_, "materials[" + std::to_string(index) + "].baseColorFactor",
                   "values must be in [0, 1]");
        }
        out->base_color[c] = static_cast<float>(v);
      }
    }
    const int tex = mat.pbrMetallicRoughness.baseColorTexture.index;
    if (tex < 0) return;
    if (static_cast<std::size_t>(tex) >= m_.textures.size())
      FailGltf(path_, "textures", "texture index out of range");
    const int src = m_.textures[static_cast<std::size_t>(tex)].source;
    if (src < 0 || static_cast<std::size_t>(src) >= m_.images.size())
      FailGltf(path_, "textures", "image index out of range");
    auto cached = image_slots_.find(src);
    if (cached != image_slots_.end()) {
      out->texture = cached->second;
      return;
    }
    const tinygltf::Image& im = m_.images[static_cast<std::size_t>(src)];
    const std::string ikey = "images[" + std::to_string(src) + "]";
    if (im.width <= 0 || im.height <= 0 || im.bits != 8 || im.component < 1 || im.component > 4) {
      FailGltf(path_, ikey, "must decode to an 8-bit image");
    }
    const std::size_t px = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height);
    if (px > limits_.max_image_pixels) FailGltf(path_, ikey, "image too large");
    if (im.image.size() != px * static_cast<std::size_t>(im.component))
      FailGltf(path_, ikey, "decoded size mismatch");
    TextureImage t;
    t.width = im.width;
    t.height = im.height;
    t.rgba.resize(px * 4);
    const auto comp = static_cast<std::size_t>(im.component);
    for (std::size_t i = 0; i < px; ++i) {
      const unsigned char* s = &im.image[i * comp];
      std::uint8_t* d = &t.rgba[i * 4];
      if (comp >= 3) {
        d[0] = s[0];
        d[1] = s[1];
        d[2] = s[2];
      } else {
        d[0] = d[1] = d[2] = s[0];
      }
      d[3] = comp == 4 ? s[3] : (comp == 2 ? s[1] : 255);
    }
    out->texture = static_cast<int>(out_->textures.size());
    image_slots_[src] = out->texture;
    out_->textures.push_back(std::move(t));
  }

  const std::string& path_;
  const tinygltf::Model& m_;
  const GltfLimits& limits_;
  Asset* out_;
  std::size_t vertices_ = 0;
  std::size_t triangles_ = 0;
  std::map<int, int> image_slots_;
};

}  // namespace

std::size_t Asset::TriangleCount() const {
  std::size_t n = 0;
  for (const MeshPrimitive& p : primitives) n += p.indices.size() / 3;
  return n;
}

Asset LoadGltfAsset(const std::string& path, const GltfLimits& limits) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) FailGltf(path, "", "asset file not found");
  if (fs::path(path).extension() != ".gltf")
    FailGltf(path, "", "only .gltf (JSON) assets are supported");
  if (fs::file_size(path, ec) > limits.max_file_bytes) FailGltf(path, "", "file too large");
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  PreValidateGltf(path, text, limits);

  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err;
  std::string warn;
  const std::string base = fs::path(path).parent_path().string();
  const bool ok = loader.LoadASCIIFromString(&model, &err, &warn, text.data(),
                                             static_cast<unsigned int>(text.size()), base);
  if (!ok) FailGltf(path, "", "tinygltf: " + (err.empty() ? std::string("cannot load") : err));
  for (std::size_t i = 0; i < model.buffers.size(); ++i) {
    if (model.buffers[i].data.size() > limits.max_buffer_bytes)
      FailGltf(path, "buffers", "buffer too large");
  }

  Asset asset;
  asset.path = path;
  Flattener flat(path, model, limits, &asset);
  std::vector<int> roots;
  if (model.defaultScene >= 0 &&
      static_cast<std::size_t>(model.defaultScene) < model.scenes.size()) {
    roots = model.scenes[static_cast<std::size_t>(model.defaultScene)].nodes;
  } else if (!model.scenes.empty()) {
    roots = model.scenes[0].nodes;
  } else {
    for (std::size_t i = 0; i < model.nodes.size(); ++i) roots.push_back(static_cast<int>(i));
  }
  for (int r : roots) flat.Node(r, Eigen::Matrix4d::Identity(), 0);
  if (asset.primitives.empty()) FailGltf(path, "meshes", "the asset contains no triangles");
  return asset;
}

}  // namespace silbench::sim::render
