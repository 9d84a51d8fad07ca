// The fast motion blur (one render, camera.motion_blur: fast) against the sub-frame integration
// it stands in for (camera.motion_blur: integrate, the reference) on the default tube scene at
// 0.3, 0.5 and 0.7 m/s, and at 0.5 m/s with the camera turned along the belt (motion off the
// rows): the pixels of the rows where the blur matters, and the boxes the classical and the
// shipped learned detector find in both.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "silbench/perception/detection.h"
#include "silbench/perception/detector_config.h"
#include "silbench/sim/tube_bench_rig.h"
#include "test_util.h"

namespace silbench::sim {
namespace {

using silbench::testing::LoadBench;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

struct Frames {
  std::vector<ImageRgb8> sharp, integrate, fast;
  std::vector<SensorFrame> integrate_frames, fast_frames;
};

// `param`: the belt speed, and " oblique" for a camera turned 18 degrees along the belt (the
// image motion then leaves the rows: the fast blur's sampled path).
Frames RunBench(const std::string& param, int frames) {
  const std::string speed = param.substr(0, param.find(' '));
  std::vector<std::string> base = {"belt.speed=" + speed, "camera.imager.noise=false",
                                   "targets.first_x=-1.2", "camera.first_frame_time=3.0"};
  if (param.find("oblique") != std::string::npos) base.push_back("camera.look_at=[0.3, 0.0, 0.88]");
  Frames out;
  for (const char* blur : {"false", "integrate", "fast"}) {
    std::vector<std::string> o = base;
    o.push_back(std::string("camera.motion_blur=") + blur);
    const bench::TubeBenchConfig c = LoadBench(o);
    TubeBenchRig rig(c.rig, c.seed);
    for (int i = 0; i < frames; ++i) {
      RigFrame f = rig.NextFrame();
      const std::string b = blur;
      if (b == "false") out.sharp.push_back(f.sensor.rgb);
      if (b == "integrate") {
        out.integrate.push_back(f.sensor.rgb);
        out.integrate_frames.push_back(std::move(f.sensor));
      }
      if (b == "fast") {
        out.fast.push_back(f.sensor.rgb);
        out.fast_frames.push_back(std::move(f.sensor));
      }
    }
  }
  return out;
}

// Every box edge's distance (px) between detections matched one to one at IoU >= 0.5; the
// number of detections without a match in *unmatched.
void EdgeDistances(const std::vector<perception::Detection>& a,
                   const std::vector<perception::Detection>& b, std::vector<double>* d,
                   int* unmatched) {
  std::vector<bool> used(b.size(), false);
  for (const perception::Detection& x : a) {
    int best = -1;
    double best_iou = 0.5;
    for (std::size_t j = 0; j < b.size(); ++j) {
      if (used[j] || b[j].class_id != x.class_id) continue;
      const double iou = perception::IoU(x.box, b[j].box);
      if (iou >= best_iou) {
        best_iou = iou;
        best = static_cast<int>(j);
      }
    }
    if (best < 0) {
      ++*unmatched;
      continue;
    }
    used[static_cast<std::size_t>(best)] = true;
    const perception::Box& y = b[static_cast<std::size_t>(best)].box;
    for (const double e : {x.box.x0 - y.x0, x.box.y0 - y.y0, x.box.x1 - y.x1, x.box.y1 - y.y1})
      d->push_back(std::abs(e));
  }
  for (const bool u : used) *unmatched += u ? 0 : 1;
}

class FastBlurTest : public ::testing::TestWithParam<const char*> {};

TEST_P(FastBlurTest, MatchesTheSubframeIntegrationInPixelsAndBoxes) {
  const Frames f = RunBench(GetParam(), 45);
  std::vector<double> diff, blurred;  // over the rows; over the pixels the blur changes
  double sharp_sum = 0.0;             // |sharp - integrate| over the pixels the blur changes
  int rows_seen = 0, rows_all = 0;
  for (std::size_t i = 0; i < f.fast.size(); ++i) {
    const ImageRgb8 &s = f.sharp[i], &r = f.integrate[i], &q = f.fast[i];
    ASSERT_EQ(q.data.size(), r.data.size());
    const std::size_t row = static_cast<std::size_t>(r.width) * 3;
    for (int y = 0; y < r.height; ++y) {
      ++rows_all;
      const auto at = static_cast<std::size_t>(y) * row;
      // The rows the blur changes: the reference differs from the sharp frame there.
      if (std::equal(s.data.begin() + static_cast<long>(at),
                     s.data.begin() + static_cast<long>(at + row),
                     r.data.begin() + static_cast<long>(at)))
        continue;
      ++rows_seen;
      for (std::size_t k = at; k < at + row; ++k) {
        diff.push_back(std::abs(static_cast<double>(q.data[k]) - r.data[k]));
        if (s.data[k] == r.data[k]) continue;
        blurred.push_back(diff.back());
        sharp_sum += std::abs(static_cast<double>(s.data[k]) - r.data[k]);
      }
    }
  }
  ASSERT_GT(rows_seen, 0);
  ASSERT_LT(rows_seen, rows_all);
  double mean = 0.0;
  for (const double d : diff) mean += d;
  mean /= static_cast<double>(diff.size());
  const double p99 = Quantile(diff, 0.99);
  const double sharp_mean =
      sharp_sum / static_cast<double>(std::max<std::size_t>(1, blurred.size()));
  double blurred_mean = 0.0;
  for (const double d : blurred) blurred_mean += d;
  blurred_mean /= static_cast<double>(std::max<std::size_t>(1, blurred.size()));
  std::printf(
      "%s m/s: %d of %d rows blurred; fast - integrate |DN| mean %.3f, p99 %.1f, max %.0f; over "
      "the %zu pixels the blur changes: mean %.2f, p99 %.1f (no blur - integrate: mean %.2f)\n",
      GetParam(), rows_seen, rows_all, mean, p99, Quantile(diff, 1.0), blurred.size(), blurred_mean,
      Quantile(blurred, 0.99), sharp_mean);
  EXPECT_LE(mean, 1.5);
  EXPECT_LE(p99, 12.0);
  EXPECT_LT(blurred_mean, 0.7 * sharp_mean);  // a blur: closer to the reference than none

  for (const char* kind : {"classical", "onnx"}) {
    const bench::TubeBenchConfig c = LoadBench({std::string("perception.detector.kind=") + kind});
    const std::unique_ptr<perception::Detector> det = perception::MakeDetector(c.pipeline.detector);
    std::vector<double> edges;
    int unmatched = 0, boxes = 0;
    for (std::size_t i = 0; i < f.fast_frames.size(); ++i) {
      const auto a = det->Detect(f.integrate_frames[i]);
      const auto b = det->Detect(f.fast_frames[i]);
      boxes += static_cast<int>(a.size());
      EdgeDistances(a, b, &edges, &unmatched);
    }
    std::printf("  %s: %d boxes, %d unmatched; edge distance median %.3f px, p95 %.3f px\n", kind,
                boxes, unmatched, Quantile(edges, 0.5), Quantile(edges, 0.95));
    ASSERT_GT(boxes, 20) << kind;
    EXPECT_LE(unmatched, std::max(1, boxes / 50)) << kind;
    EXPECT_LE(Quantile(edges, 0.5), 0.5) << kind;
    EXPECT_LE(Quantile(edges, 0.95), 1.5) << kind;
  }
}

INSTANTIATE_TEST_SUITE_P(Speeds, FastBlurTest,
                         ::testing::Values("0.3", "0.5", "0.7", "0.5 oblique"));

}  // namespace
}  // namespace silbench::sim
