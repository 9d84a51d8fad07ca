// The fast motion blur (motion_blur.h FastBlurInto): the exposure's integral from one render.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "motion_blur.h"

namespace silbench::sim::render {
namespace {

constexpr double kRowMotionPx = 0.05;  // vertical motion below this: integrate along the row
constexpr double kStillPx = 1e-3;      // motion below this: the pixel stays as captured

// What one row of the band needs: each pixel's moving flag and image motion over the exposure.
struct RowMotion {
  std::vector<std::uint8_t> moving;
  std::vector<double> du, dv;
  std::vector<int> left;  // scratch: the nearest moving pixel at or left of each
  double reach = 0.0;     // the largest |du| of the row's moving pixels
  bool along_row = true;  // every moving pixel's |dv| below kRowMotionPx
  int x0 = 0, x1 = 0;     // the pixels the row's blur can change: [x0, x1)
};

class FastBlur {
 public:
  FastBlur(const CameraModel& camera, const DepthImage& depth, const IdImage& ids,
           const RenderOutput& layer, const BlurMotion& motion, const ImageRgb8& rgb)
      : k_(camera.intrinsics),
        R_CW_(camera.X_WC.linear().transpose()),
        depth_(depth),
        ids_(ids),
        layer_(layer),
        rgb_(rgb),
        w_(rgb.width),
        h_(rgb.height) {
    for (const Eigen::Vector3d& d : motion.by_id) by_id_.push_back(R_CW_ * d);
    other_ = R_CW_ * motion.other;
  }

  bool Moving(int x, int y) const {
    const std::size_t i =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x);
    if (depth_.data[i] != layer_.depth.data[i]) return true;
    const std::uint8_t* a = &rgb_.data[3 * i];
    const std::uint8_t* b = &layer_.rgb.data[3 * i];
    return a[0] != b[0] || a[1] != b[1] || a[2] != b[2];
  }

  // Row y's moving pixels and their image motion; a still pixel takes the motion of the nearest
  // moving pixel of the row within its reach (else none).
  void Motion(int y, RowMotion* m) const {
    // du and dv are zeroed only where they are read: [x0, x1) (set below).
    m->moving.resize(static_cast<std::size_t>(w_));
    m->du.resize(static_cast<std::size_t>(w_));
    m->dv.resize(static_cast<std::size_t>(w_));
    m->reach = 0.0;
    m->along_row = true;
    int lo = w_, hi = -1;
    {  // the moving flags, branch-free (it vectorises)
      const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w_);
      const float* d = &depth_.data[row];
      const float* ds = &layer_.depth.data[row];
      const std::uint8_t* c = &rgb_.data[3 * row];
      const std::uint8_t* cs = &layer_.rgb.data[3 * row];
      std::uint8_t* flag = m->moving.data();
      for (std::size_t x = 0; x < static_cast<std::size_t>(w_); ++x) {
        flag[x] = static_cast<std::uint8_t>((d[x] != ds[x]) | (c[3 * x] != cs[3 * x]) |
                                            (c[3 * x + 1] != cs[3 * x + 1]) |
                                            (c[3 * x + 2] != cs[3 * x + 2]));
      }
    }
    for (int x = 0; x < w_; ++x) {
      if (!m->moving[static_cast<std::size_t>(x)]) continue;
      lo = std::min(lo, x);
      hi = x;
    }
    if (hi >= 0) {
      std::fill(m->du.begin() + lo, m->du.begin() + hi + 1, 0.0);
      std::fill(m->dv.begin() + lo, m->dv.begin() + hi + 1, 0.0);
    }
    for (int x = lo; x <= hi; ++x) {
      const auto xi = static_cast<std::size_t>(x);
      if (!m->moving[xi]) continue;
      const float z = depth_.at(x, y);
      if (!(z > 0.0f)) continue;
      const std::uint16_t id = ids_.at(x, y);
      const Eigen::Vector3d& d = id > 0 && id < by_id_.size() ? by_id_[id] : other_;
      // The point seen at (x, y) at depth z, moved by -d/2 and +d/2 (camera frame), projected.
      const double X = (x + 0.5 - k_.cx) * z / k_.fx, Y = (y + 0.5 - k_.cy) * z / k_.fy;
      const double z0 = z - 0.5 * d.z(), z1 = z + 0.5 * d.z();
      if (!(z0 > 0.0 && z1 > 0.0)) continue;
      m->du[xi] = k_.fx * ((X + 0.5 * d.x()) / z1 - (X - 0.5 * d.x()) / z0);
      m->dv[xi] = k_.fy * ((Y + 0.5 * d.y()) / z1 - (Y - 0.5 * d.y()) / z0);
      m->reach = std::max(m->reach, std::abs(m->du[xi]));
      if (std::abs(m->dv[xi]) >= kRowMotionPx) m->along_row = false;
    }
    // Still pixels: the motion of the nearest moving pixel (left or right) within the reach.
    const double reach = m->reach + 1.0;
    const int span = static_cast<int>(std::ceil(reach)) + 1;
    m->x0 = hi < 0 ? 0 : std::max(0, lo - span);
    m->x1 = hi < 0 ? 0 : std::min(w_, hi + 1 + span);
    if (hi >= 0) {
      std::fill(m->du.begin() + m->x0, m->du.begin() + lo, 0.0);
      std::fill(m->dv.begin() + m->x0, m->dv.begin() + lo, 0.0);
      std::fill(m->du.begin() + hi + 1, m->du.begin() + m->x1, 0.0);
      std::fill(m->dv.begin() + hi + 1, m->dv.begin() + m->x1, 0.0);
    }
    std::vector<int>& left = m->left;
    left.resize(static_cast<std::size_t>(w_));
    for (int x = m->x0, last = -1; x < m->x1; ++x) {
      if (m->moving[static_cast<std::size_t>(x)]) last = x;
      left[static_cast<std::size_t>(x)] = last;
    }
    for (int x = m->x1 - 1, next = -1; x >= m->x0; --x) {
      const auto xi = static_cast<std::size_t>(x);
      if (m->moving[xi]) {
        next = x;
        continue;
      }
      const int l = left[xi];
      int from = -1;
      if (l >= 0 && x - l <= reach) from = l;
      if (next >= 0 && next - x <= reach && (from < 0 || next - x < x - l)) from = next;
      if (from < 0) continue;
      m->du[xi] = m->du[static_cast<std::size_t>(from)];
      m->dv[xi] = m->dv[static_cast<std::size_t>(from)];
    }
  }

  // Row y along the row: the integral of the moving colour over [x + 0.5 -+ |du| / 2] from the
  // row's prefix sums (pixels as boxes, the row's ends extended), the static layer filling what
  // is not moving.
  void AlongRow(int y, const RowMotion& m, std::uint8_t* out) {
    // Pixels [x0, x1): each one's moving colour and weight (premultiplied), and their running
    // sums from x0; what lies outside is still (weight 0), or beyond the image's ends.
    const auto x0 = static_cast<std::size_t>(m.x0), x1 = static_cast<std::size_t>(m.x1);
    const std::size_t n = x1 - x0;
    value_.resize(4 * n);
    prefix_.resize(4 * (n + 1));
    const std::uint8_t* src = &rgb_.data[rgb_.Index(0, y)];
    for (std::size_t c = 0; c < 4; ++c) prefix_[c] = 0.0f;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t x = x0 + i;
      const float mv = m.moving[x];
      float* v = &value_[4 * i];
      v[0] = mv * src[3 * x];
      v[1] = mv * src[3 * x + 1];
      v[2] = mv * src[3 * x + 2];
      v[3] = mv;
      for (std::size_t c = 0; c < 4; ++c) prefix_[4 * (i + 1) + c] = prefix_[4 * i + c] + v[c];
    }
    // The integral over [x0, t] of the four channels (pixel k covers [k, k + 1)); the image's
    // end pixels extend beyond it, the still pixels outside [x0, x1) add nothing.
    const auto lo = static_cast<double>(x0), hi = static_cast<double>(x1);
    const bool left_end = x0 == 0, right_end = x1 == static_cast<std::size_t>(w_);
    const auto integral = [&](double t, double* r) {
      std::size_t k = 0;
      double f = 0.0;
      if (t <= lo) {
        if (!left_end) {
          for (std::size_t c = 0; c < 4; ++c) r[c] = 0.0;
          return;
        }
        f = t - lo;  // the first pixel extended to the left
      } else if (t >= hi) {
        if (!right_end) {
          for (std::size_t c = 0; c < 4; ++c) r[c] = prefix_[4 * n + c];
          return;
        }
        k = n - 1;  // the last pixel extended to the right
        f = t - (hi - 1.0);
      } else {
        k = static_cast<std::size_t>(t - lo);
        f = t - lo - static_cast<double>(k);
      }
      for (std::size_t c = 0; c < 4; ++c) r[c] = prefix_[4 * k + c] + f * value_[4 * k + c];
    };
    const std::uint8_t* layer = &layer_.rgb.data[layer_.rgb.Index(0, y)];
    for (std::size_t x = x0; x < x1; ++x) {
      const double len = std::abs(m.du[x]);
      if (len < kStillPx) continue;
      const double a = static_cast<double>(x) + 0.5 - 0.5 * len;
      double ia[4], ib[4];
      integral(a, ia);
      integral(a + len, ib);
      const double inv = 1.0 / len, still = len - (ib[3] - ia[3]);
      for (std::size_t c = 0; c < 3; ++c) {
        const double v = (ib[c] - ia[c] + layer[3 * x + c] * still) * inv;
        out[3 * x + c] = static_cast<std::uint8_t>(std::clamp(v + 0.5, 0.0, 255.0));
      }
    }
  }

  // Row y in any direction: samples at most 0.5 px apart along the motion, each the capture's
  // moving colour (bilinear, weighted by how much of it moves) over the static layer.
  void Sampled(int y, const RowMotion& m, std::uint8_t* out) const {
    const std::uint8_t* layer = &layer_.rgb.data[layer_.rgb.Index(0, y)];
    for (int x = m.x0; x < m.x1; ++x) {
      const auto xi = static_cast<std::size_t>(x);
      const double len = std::hypot(m.du[xi], m.dv[xi]);
      if (len < kStillPx) continue;
      const int n = std::max(2, static_cast<int>(std::ceil(len / 0.5)));
      double sum[3] = {0, 0, 0};
      for (int i = 0; i < n; ++i) {
        const double s = (i + 0.5) / n - 0.5;
        double px[4];
        Bilinear(x + 0.5 - s * m.du[xi] - 0.5, y + 0.5 - s * m.dv[xi] - 0.5, px);
        for (int c = 0; c < 3; ++c)
          sum[c] += px[c] + (1.0 - px[3]) * layer[3 * xi + static_cast<std::size_t>(c)];
      }
      for (int c = 0; c < 3; ++c) {
        out[3 * xi + static_cast<std::size_t>(c)] =
            static_cast<std::uint8_t>(std::clamp(sum[c] / n + 0.5, 0.0, 255.0));
      }
    }
  }

 private:
  // The moving colour (premultiplied by the moving flag) and the flag at (fx, fy), bilinear
  // between pixel centres, clamped to the image.
  void Bilinear(double fx, double fy, double* px) const {
    fx = std::clamp(fx, 0.0, w_ - 1.0);
    fy = std::clamp(fy, 0.0, h_ - 1.0);
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const int x1 = std::min(x0 + 1, w_ - 1), y1 = std::min(y0 + 1, h_ - 1);
    const double ax = fx - x0, ay = fy - y0;
    for (int c = 0; c < 4; ++c) px[c] = 0.0;
    const int xs[2] = {x0, x1}, ys[2] = {y0, y1};
    const double wx[2] = {1.0 - ax, ax}, wy[2] = {1.0 - ay, ay};
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i) {
        const double wgt = wx[i] * wy[j];
        if (wgt == 0.0 || !Moving(xs[i], ys[j])) continue;
        const std::uint8_t* p = &rgb_.data[rgb_.Index(xs[i], ys[j])];
        for (int c = 0; c < 3; ++c) px[c] += wgt * p[c];
        px[3] += wgt;
      }
    }
  }

  const CameraIntrinsics& k_;
  const Eigen::Matrix3d R_CW_;
  const DepthImage& depth_;
  const IdImage& ids_;
  const RenderOutput& layer_;
  const ImageRgb8& rgb_;
  const int w_, h_;
  std::vector<Eigen::Vector3d> by_id_;
  Eigen::Vector3d other_;
  std::vector<float> prefix_, value_;  // AlongRow: row sums are whole numbers < 2^24
};

}  // namespace

void FastBlurInto(const CameraModel& camera, const RowBand& band, const DepthImage& depth,
                  const IdImage& ids, const RenderOutput& static_layer, const BlurMotion& motion,
                  ImageRgb8* rgb) {
  if (band.end <= band.begin) return;
  const int w = rgb->width;
  const bool have_layer = static_layer.rgb.width == w && static_layer.depth.width == w;
  RenderOutput none;
  if (!have_layer) {  // no static items: every drawn pixel moves, the background is black
    none.rgb = ImageRgb8(w, rgb->height, 3);
    none.depth = DepthImage(w, rgb->height, 1);
  }
  // The capture is read until every row is blurred: the rows are formed apart, then written.
  const std::size_t row_bytes = static_cast<std::size_t>(w) * 3;
  const auto first = static_cast<std::size_t>(band.begin) * row_bytes;
  std::vector<std::uint8_t> blurred(
      rgb->data.begin() + static_cast<std::ptrdiff_t>(first),
      rgb->data.begin() + static_cast<std::ptrdiff_t>(first) +
          static_cast<std::ptrdiff_t>(static_cast<std::size_t>(band.end - band.begin) * row_bytes));
  FastBlur blur(camera, depth, ids, have_layer ? static_layer : none, motion, *rgb);
  RowMotion m;
  for (int y = band.begin; y < band.end; ++y) {
    blur.Motion(y, &m);
    if (m.reach < kStillPx && m.along_row) continue;
    std::uint8_t* out = &blurred[static_cast<std::size_t>(y - band.begin) * row_bytes];
    if (m.along_row) {
      blur.AlongRow(y, m, out);
    } else {
      blur.Sampled(y, m, out);
    }
  }
  std::copy(blurred.begin(), blurred.end(), rgb->data.begin() + static_cast<std::ptrdiff_t>(first));
}

}  // namespace silbench::sim::render
