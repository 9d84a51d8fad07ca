// The checks a .gltf file's JSON passes before tinygltf reads it or touches any file it names:
// nesting depth (tinygltf converts `extras` recursively), buffer and image URIs (plain relative
// paths inside the asset's folder: no schemes, absolute paths, '..' or percent-encoding), buffer
// and image sizes against GltfLimits and the files on disk (bytes), and every bufferView, accessor
// and image bufferView inside what it points into (tinygltf decodes images from bufferViews
// without a bounds check). Input: the file's path (for messages and its folder) and its text.
// Output: nothing, or an InputError naming the file, the glTF key and, where known, the line.
// Private to sim/render.
#pragma once

#include <string>

#include "silbench/sim/render/gltf_asset.h"

namespace silbench::sim::render {

// Throws the InputError of a bad asset: the file, the glTF key ("buffers[0].uri") and, where
// known, the line (1-based; 0: unknown).
[[noreturn]] void FailGltf(const std::string& path, const std::string& key, const std::string& msg,
                           int line = 0);

// Checks the JSON before tinygltf touches any file it names.
void PreValidateGltf(const std::string& path, const std::string& text, const GltfLimits& limits);

}  // namespace silbench::sim::render
