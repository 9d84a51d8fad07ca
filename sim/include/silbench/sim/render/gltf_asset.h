// glTF 2.0 assets (loaded with tinygltf, which stays private to this module) flattened to plain
// triangle meshes in the asset's frame.
//
// Untrusted input: the loader rejects absolute paths, '..' and URI schemes in buffer and image
// URIs, bounds buffer and image sizes, and checks every accessor and index against its buffer, so a
// malformed file gives an InputError (file, key, message), never a crash.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace silbench::sim::render {

struct TextureImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // 4 channels, row 0 = top of the image
};

struct MeshPrimitive {
  std::vector<float> positions;        // x y z per vertex, metres, asset frame
  std::vector<float> normals;          // unit, per vertex
  std::vector<float> uvs;              // u v per vertex (0 when the asset has none)
  std::vector<std::uint32_t> indices;  // triangles
  Eigen::Vector4f base_color{1.0f, 1.0f, 1.0f, 1.0f};
  int texture = -1;  // index into Asset::textures, -1 for none
  // Surface relief and gloss (built assets only; glTF files load without): a height map (index
  // into Asset::textures, its red channel 0..255 for 0..relief_height, in the asset frame's
  // units) that bends the normal per pixel, and a Blinn-Phong highlight of the sun of this
  // strength and exponent. Either makes the renderer light the primitive per pixel.
  int relief_texture = -1;
  float relief_height = 0.0f;
  float specular = 0.0f;
  float shininess = 1.0f;
};

struct Asset {
  std::string path;
  std::vector<MeshPrimitive> primitives;
  std::vector<TextureImage> textures;
  std::size_t TriangleCount() const;
};

struct GltfLimits {
  std::size_t max_file_bytes = 16u << 20;    // the .gltf JSON itself
  std::size_t max_json_depth = 64;           // arrays and objects inside each other
  std::size_t max_buffer_bytes = 64u << 20;  // per buffer
  std::size_t max_total_bytes = 128u << 20;  // all buffers
  std::size_t max_image_pixels = 4096u * 4096u;
  std::size_t max_vertices = 1u << 20;
  std::size_t max_triangles = 1u << 20;
};

// Loads a .gltf (JSON + external or embedded-in-buffer data). Throws InputError naming `path`.
Asset LoadGltfAsset(const std::string& path, const GltfLimits& limits = {});

}  // namespace silbench::sim::render
