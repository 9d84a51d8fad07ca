// PNG files through libpng: 8-bit RGB, 16-bit grey (depth in mm, instance ids).
// Writes are deterministic (fixed compression settings, no timestamps).
#pragma once

#include <cstdint>
#include <string>

#include "silbench/core/image.h"

namespace silbench::experiments {

// kSmall: zlib level 1 with the SUB filter. kFast: run-length zlib (about 3x faster to write,
// files a little larger; for bulk output such as datasets).
enum class PngSpeed { kSmall, kFast };

void WritePngRgb8(const std::string& path, const ImageRgb8& image,
                  PngSpeed speed = PngSpeed::kSmall);
void WritePngGray16(const std::string& path, const Image<std::uint16_t>& image,
                    PngSpeed speed = PngSpeed::kSmall);

// Readers for tests and tools; throw std::runtime_error naming the file.
ImageRgb8 ReadPngRgb8(const std::string& path);
Image<std::uint16_t> ReadPngGray16(const std::string& path);

// Depth in metres → uint16 millimetres (0 stays 0; clamps at 65535).
Image<std::uint16_t> DepthToMillimetres(const DepthImage& depth);

}  // namespace silbench::experiments
