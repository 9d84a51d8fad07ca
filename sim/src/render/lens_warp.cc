#include "silbench/sim/render/lens_warp.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <string>

namespace silbench::sim::render {
namespace {

// Where lens pixel (u, v) looks in a pinhole image of the same focal lengths centred at (cx, cy).
Eigen::Vector2d PinholePixel(const CameraIntrinsics& lens, double u, double v, double cx,
                             double cy) {
  const Eigen::Vector2d x =
      Undistort(lens.distortion, {(u - lens.cx) / lens.fx, (v - lens.cy) / lens.fy});
  return {lens.fx * x.x() + cx, lens.fy * x.y() + cy};
}

}  // namespace

CameraIntrinsics PinholeRenderIntrinsics(const CameraIntrinsics& lens) {
  CameraIntrinsics out = lens;
  out.distortion = {};
  if (!lens.HasDistortion()) return out;
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  auto see = [&](double u, double v) {
    const Eigen::Vector2d p = PinholePixel(lens, u, v, lens.cx, lens.cy);
    u0 = std::min(u0, p.x());
    u1 = std::max(u1, p.x());
    v0 = std::min(v0, p.y());
    v1 = std::max(v1, p.y());
  };
  // The image border (pixel edges) and, for lenses whose extremes lie inside, a coarse grid.
  const double w = lens.width, h = lens.height;
  for (int i = 0; i <= 64; ++i) {
    const double s = i / 64.0;
    see(-0.5 + s * w, -0.5);
    see(-0.5 + s * w, h - 0.5);
    see(-0.5, -0.5 + s * h);
    see(w - 0.5, -0.5 + s * h);
    for (int j = 1; j < 64; j += 4) see(-0.5 + s * w, -0.5 + j / 64.0 * h);
  }
  const double lo_u = std::floor(u0) - 2.0, hi_u = std::ceil(u1) + 2.0;
  const double lo_v = std::floor(v0) - 2.0, hi_v = std::ceil(v1) + 2.0;
  if (!(hi_u - lo_u < 8192.0 && hi_v - lo_v < 8192.0)) {
    throw std::invalid_argument("lens distortion too strong: its pinhole render would be " +
                                std::to_string(hi_u - lo_u) + " x " + std::to_string(hi_v - lo_v) +
                                " px");
  }
  out.width = static_cast<int>(hi_u - lo_u) + 1;
  out.height = static_cast<int>(hi_v - lo_v) + 1;
  out.cx = lens.cx - lo_u;
  out.cy = lens.cy - lo_v;
  return out;
}

LensWarp::LensWarp(const CameraIntrinsics& lens, const CameraIntrinsics& pinhole)
    : width_(lens.width), height_(lens.height), src_width_(pinhole.width) {
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  top_left_.resize(n);
  weights_.resize(n);
  nearest_.resize(n);
  src_row_lo_.assign(static_cast<std::size_t>(height_), pinhole.height);
  src_row_hi_.assign(static_cast<std::size_t>(height_), -1);
  for (int v = 0; v < height_; ++v) {
    std::int32_t& lo = src_row_lo_[static_cast<std::size_t>(v)];
    std::int32_t& hi = src_row_hi_[static_cast<std::size_t>(v)];
    for (int u = 0; u < width_; ++u) {
      const Eigen::Vector2d p = PinholePixel(lens, u, v, pinhole.cx, pinhole.cy);
      const double x = std::clamp(p.x(), 0.0, pinhole.width - 1.001);
      const double y = std::clamp(p.y(), 0.0, pinhole.height - 1.001);
      const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
      const std::size_t i = static_cast<std::size_t>(v) * width_ + u;
      top_left_[i] = y0 * src_width_ + x0;
      const int fx = static_cast<int>(std::lround((x - x0) * 128.0));
      const int fy = static_cast<int>(std::lround((y - y0) * 128.0));
      weights_[i] = {static_cast<std::uint16_t>((128 - fx) * (128 - fy)),
                     static_cast<std::uint16_t>(fx * (128 - fy)),
                     static_cast<std::uint16_t>((128 - fx) * fy),
                     static_cast<std::uint16_t>(fx * fy)};
      nearest_[i] =
          static_cast<int>(std::lround(y)) * src_width_ + static_cast<int>(std::lround(x));
      lo = std::min(lo, y0);
      hi = std::max(hi, y0 + 1);  // the bilinear footprint's lower row (and the nearest's)
    }
  }
}

namespace {

// The pixel range [first, last) of lens rows [row_begin, row_end) (-1: to the last row).
void PixelRange(int width, int height, int row_begin, int row_end, std::size_t* first,
                std::size_t* last) {
  const int e = row_end < 0 ? height : std::min(row_end, height);
  const int b = std::clamp(row_begin, 0, e);
  *first = static_cast<std::size_t>(b) * static_cast<std::size_t>(width);
  *last = static_cast<std::size_t>(e) * static_cast<std::size_t>(width);
}

}  // namespace

void LensWarp::RowsReading(int src_begin, int src_end, int* begin, int* end) const {
  *begin = height_;
  *end = 0;
  for (int v = 0; v < height_; ++v) {
    const std::size_t r = static_cast<std::size_t>(v);
    if (src_row_hi_[r] >= src_begin && src_row_lo_[r] < src_end) {
      *begin = std::min(*begin, v);
      *end = v + 1;
    }
  }
  if (*end <= *begin) *begin = *end = 0;
}

void LensWarp::Rgb(const ImageRgb8& pinhole, ImageRgb8* lens, int row_begin, int row_end) const {
  if (lens->width != width_ || lens->height != height_) *lens = ImageRgb8(width_, height_, 3);
  const std::uint8_t* s = pinhole.data.data();
  std::uint8_t* d = lens->data.data();
  const std::size_t row = static_cast<std::size_t>(src_width_) * 3;
  std::size_t first = 0, last = 0;
  PixelRange(width_, height_, row_begin, row_end, &first, &last);
  for (std::size_t i = first; i < last; ++i) {
    const std::uint8_t* a = s + static_cast<std::size_t>(top_left_[i]) * 3;
    const std::uint8_t* b = a + row;
    const std::array<std::uint16_t, 4>& w = weights_[i];
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t sum = std::uint32_t{w[0]} * a[c] + std::uint32_t{w[1]} * a[3 + c] +
                                std::uint32_t{w[2]} * b[c] + std::uint32_t{w[3]} * b[3 + c];
      d[3 * i + static_cast<std::size_t>(c)] = static_cast<std::uint8_t>((sum + 8192u) >> 14);
    }
  }
}

void LensWarp::Depth(const DepthImage& pinhole, DepthImage* lens, int row_begin,
                     int row_end) const {
  if (lens->width != width_ || lens->height != height_) *lens = DepthImage(width_, height_, 1);
  std::size_t first = 0, last = 0;
  PixelRange(width_, height_, row_begin, row_end, &first, &last);
  for (std::size_t i = first; i < last; ++i) {
    lens->data[i] = pinhole.data[static_cast<std::size_t>(nearest_[i])];
  }
}

void LensWarp::Ids(const IdImage& pinhole, IdImage* lens, int row_begin, int row_end) const {
  if (lens->width != width_ || lens->height != height_) *lens = IdImage(width_, height_, 1);
  std::size_t first = 0, last = 0;
  PixelRange(width_, height_, row_begin, row_end, &first, &last);
  for (std::size_t i = first; i < last; ++i) {
    lens->data[i] = pinhole.data[static_cast<std::size_t>(nearest_[i])];
  }
}

namespace {

bool SameIntrinsics(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.distortion == b.distortion;
}

}  // namespace

std::shared_ptr<const LensWarp> SharedLensWarp(const CameraIntrinsics& lens,
                                               const CameraIntrinsics& pinhole) {
  struct Entry {
    CameraIntrinsics lens, pinhole;
    std::shared_ptr<const LensWarp> warp;
  };
  static std::mutex mutex;
  static std::deque<Entry> cache;
  std::lock_guard<std::mutex> lock(mutex);
  for (const Entry& e : cache) {
    if (SameIntrinsics(e.lens, lens) && SameIntrinsics(e.pinhole, pinhole)) return e.warp;
  }
  if (cache.size() >= 6) cache.pop_front();  // a litchi rig's three cameras, twice
  cache.push_back({lens, pinhole, std::make_shared<const LensWarp>(lens, pinhole)});
  return cache.back().warp;
}

}  // namespace silbench::sim::render
