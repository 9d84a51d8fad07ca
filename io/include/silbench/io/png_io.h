// PNG files through libpng: 8-bit RGB, 16-bit grey (depth in mm, instance ids).
// Writes are deterministic (fixed compression settings, no timestamps).
#pragma once

#include <cstdint>
#include <string>

#include "silbench/core/image.h"

namespace silbench::io {

// Throw std::logic_error unless the image has 3 (RGB) or 1 (grey) channels, and
// std::runtime_error naming the file when it cannot be written.
void WritePngRgb8(const std::string& path, const ImageRgb8& image);
void WritePngGray16(const std::string& path, const Image<std::uint16_t>& image);

// The same PNGs as bytes in memory, compressed with libdeflate (level 1, SUB filter) instead of
// libpng + zlib: several times faster, files about as small; for bulk output (datasets).
// std::logic_error for a wrong channel count, as the writers above.
std::string EncodePngRgb8(const ImageRgb8& image);
std::string EncodePngGray16(const Image<std::uint16_t>& image);

// Readers for tests and tools; throw std::runtime_error naming the file.
ImageRgb8 ReadPngRgb8(const std::string& path);
Image<std::uint16_t> ReadPngGray16(const std::string& path);

// Depth in metres → uint16 millimetres, rounded (0, negative and NaN give 0, the invalid value;
// clamps at 65535).
Image<std::uint16_t> DepthToMillimetres(const DepthImage& depth);

}  // namespace silbench::io
