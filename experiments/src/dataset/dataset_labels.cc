#include "silbench/experiments/dataset/dataset_labels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "silbench/core/units.h"

namespace silbench::experiments {

const char* LabelStatusName(LabelStatus s) {
  switch (s) {
    case LabelStatus::kKept:
      return "kept";
    case LabelStatus::kFlagged:
      return "flagged";
    case LabelStatus::kOccluded:
      return "dropped_occluded";
    case LabelStatus::kLowVisibility:
      return "dropped_low_visibility";
  }
  return "?";
}

std::vector<Label> MakeLabels(const IdImage& mask, const std::vector<LabelObject>& objects,
                              const LabelPolicy& policy) {
  // id -> the objects it belongs to (a fruit's id is also its cluster's).
  constexpr int kMaxOwners = 3;
  std::vector<std::array<int, kMaxOwners>> owners(65536);
  for (auto& o : owners) o.fill(-1);
  std::vector<Label> labels(objects.size());
  for (std::size_t i = 0; i < objects.size(); ++i) {
    labels[i].object = objects[i];
    labels[i].x0 = mask.width;
    labels[i].y0 = mask.height;
    labels[i].x1 = -1;
    labels[i].y1 = -1;
    for (std::uint16_t id : objects[i].ids) {
      auto& slot = owners[id];
      int k = 0;
      while (k < kMaxOwners && slot[static_cast<std::size_t>(k)] >= 0) ++k;
      if (k == kMaxOwners) throw std::logic_error("an instance id belongs to too many labels");
      slot[static_cast<std::size_t>(k)] = static_cast<int>(i);
    }
  }
  for (int y = 0; y < mask.height; ++y) {
    const std::uint16_t* row = &mask.data[mask.Index(0, y)];
    for (int x = 0; x < mask.width; ++x) {
      if (row[x] == 0) continue;
      for (int owner : owners[row[x]]) {
        if (owner < 0) break;
        Label& l = labels[static_cast<std::size_t>(owner)];
        ++l.pixels;
        l.x0 = std::min(l.x0, x);
        l.y0 = std::min(l.y0, y);
        l.x1 = std::max(l.x1, x);
        l.y1 = std::max(l.y1, y);
      }
    }
  }
  for (Label& l : labels) {
    if (l.pixels == 0) {
      l.x0 = l.y0 = l.x1 = l.y1 = 0;
      l.status = LabelStatus::kOccluded;
      continue;
    }
    ++l.x1;  // pixel edges
    ++l.y1;
    l.visible_fraction =
        l.object.full_area_px > 0.0 ? std::min(1.0, l.pixels / l.object.full_area_px) : 1.0;
    l.cut_by_border = l.x0 == 0 || l.y0 == 0 || l.x1 == mask.width || l.y1 == mask.height;
    const bool enough =
        l.pixels >= policy.min_visible_pixels && l.visible_fraction >= policy.min_visible_fraction;
    l.status = enough                       ? LabelStatus::kKept
               : policy.flag_low_visibility ? LabelStatus::kFlagged
                                            : LabelStatus::kLowVisibility;
  }
  return labels;
}

std::vector<std::uint32_t> MaskRuns(const IdImage& mask, const Label& label) {
  std::vector<std::uint32_t> runs;
  bool value = false;  // runs alternate, starting with background
  std::uint64_t run = 0;
  auto push = [&](bool v, std::uint64_t n) {
    if (n == 0) return;
    if (v != value) {
      runs.push_back(static_cast<std::uint32_t>(run));
      value = v;
      run = 0;
    }
    run += n;
  };
  std::array<bool, 65536> member{};
  for (std::uint16_t id : label.object.ids) member[id] = true;
  const std::uint64_t h = static_cast<std::uint64_t>(mask.height);
  for (int x = 0; x < mask.width; ++x) {
    if (label.pixels == 0 || x < label.x0 || x >= label.x1) {
      push(false, h);
      continue;
    }
    push(false, static_cast<std::uint64_t>(label.y0));
    for (int y = label.y0; y < label.y1; ++y) push(member[mask.at(x, y)], 1);
    push(false, h - static_cast<std::uint64_t>(label.y1));
  }
  runs.push_back(static_cast<std::uint32_t>(run));
  return runs;
}

// pycocotools' rleToString: each count (minus the one two back, from the third on) as 5-bit
// groups, low first, 0x20 = more follows, 0x10 = sign of the last group, offset by 48.
std::string CompressRle(const std::vector<std::uint32_t>& runs) {
  std::string s;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::int64_t x = runs[i];
    if (i > 2) x -= static_cast<std::int64_t>(runs[i - 2]);
    bool more = true;
    while (more) {
      std::int64_t c = x & 0x1f;
      x >>= 5;  // arithmetic shift: negative values stay negative
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s.push_back(static_cast<char>(c + 48));
    }
  }
  return s;
}

std::vector<std::uint32_t> DecompressRle(const std::string& counts) {
  std::vector<std::uint32_t> runs;
  std::size_t p = 0;
  while (p < counts.size()) {
    std::int64_t x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= counts.size() || k > 12) throw std::runtime_error("truncated RLE string");
      const std::int64_t c = static_cast<unsigned char>(counts[p]) - 48;
      if (c < 0 || c > 63) throw std::runtime_error("invalid RLE character");
      x |= (c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x |= -(std::int64_t{1} << (5 * k));
    }
    if (runs.size() > 2) x += runs[runs.size() - 2];
    if (x < 0 || x > 0xffffffffLL) throw std::runtime_error("invalid RLE count");
    runs.push_back(static_cast<std::uint32_t>(x));
  }
  return runs;
}

namespace {

cv::Mat Wrap(ImageRgb8* image) {
  return cv::Mat(image->height, image->width, CV_8UC3, image->data.data());
}

}  // namespace

void MotionBlur(ImageRgb8* image, double length_px, double angle_deg) {
  const int n = std::max(1, static_cast<int>(std::lround(length_px)));
  const int size = n | 1;  // odd, centred
  cv::Mat kernel = cv::Mat::zeros(size, size, CV_32F);
  const double a = angle_deg * kPi / 180.0;
  const double c = 0.5 * (size - 1);
  // n samples along the line, each spread bilinearly over its four pixels.
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : (i / static_cast<double>(n - 1) - 0.5) * (n - 1);
    const double x = c + t * std::cos(a), y = c - t * std::sin(a);
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    const int xs[4] = {x0, x0 + 1, x0, x0 + 1}, ys[4] = {y0, y0, y0 + 1, y0 + 1};
    for (int k = 0; k < 4; ++k) {
      if (xs[k] >= 0 && ys[k] >= 0 && xs[k] < size && ys[k] < size)
        kernel.at<float>(ys[k], xs[k]) += static_cast<float>(w[k]);
    }
  }
  kernel /= cv::sum(kernel)[0];
  cv::Mat m = Wrap(image);
  cv::Mat out;
  cv::filter2D(m, out, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  out.copyTo(m);
}

void Brightness(ImageRgb8* image, double factor) {
  for (std::uint8_t& v : image->data) {
    v = static_cast<std::uint8_t>(std::clamp(std::lround(v * factor), 0L, 255L));
  }
}

void Sharpen(ImageRgb8* image, double strength) {
  const float s = static_cast<float>(strength);
  const cv::Mat kernel = (cv::Mat_<float>(3, 3) << 0, -s, 0, -s, 1 + 4 * s, -s, 0, -s, 0);
  cv::Mat m = Wrap(image);
  cv::Mat out;
  cv::filter2D(m, out, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  out.copyTo(m);
}

void CopyCut(ImageRgb8* image, IdImage* mask, const std::vector<CutRect>& rects) {
  for (const CutRect& r : rects) {
    const int x0 = std::clamp(r.x0, 0, image->width), x1 = std::clamp(r.x1, 0, image->width);
    const int y0 = std::clamp(r.y0, 0, image->height), y1 = std::clamp(r.y1, 0, image->height);
    const auto g = static_cast<std::uint8_t>(std::clamp(r.grey, 0, 255));
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        std::uint8_t* p = &image->data[image->Index(x, y)];
        p[0] = p[1] = p[2] = g;
        mask->data[mask->Index(x, y)] = 0;
      }
    }
  }
}

}  // namespace silbench::experiments
