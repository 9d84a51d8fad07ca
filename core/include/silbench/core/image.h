// A dense, row-major image with interleaved channels. Row 0 is the top of the image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace silbench {

// Sizes in pixels; nothing is checked: negative sizes are not refused, and at()/Index() do no
// bounds checks (a pixel outside [0, width) x [0, height) is undefined behaviour).
template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<T> data;  // size width * height * channels

  Image() = default;
  Image(int w, int h, int c, T fill = T{})
      : width(w),
        height(h),
        channels(c),
        data(
            static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * static_cast<std::size_t>(c),
            fill) {}

  bool empty() const { return data.empty(); }
  std::size_t Index(int x, int y, int c = 0) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
            static_cast<std::size_t>(x)) *
               static_cast<std::size_t>(channels) +
           static_cast<std::size_t>(c);
  }
  T& at(int x, int y, int c = 0) { return data[Index(x, y, c)]; }
  const T& at(int x, int y, int c = 0) const { return data[Index(x, y, c)]; }
};

using ImageRgb8 = Image<std::uint8_t>;  // 3 channels, sRGB-ish display values
using DepthImage = Image<float>;        // metres along the optical axis; 0 = invalid
using IdImage = Image<std::uint16_t>;   // instance ids; 0 = background / static scenery

}  // namespace silbench
