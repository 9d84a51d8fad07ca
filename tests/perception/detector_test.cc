// The detectors on rendered bench frames (blur and noise on): one box per tube, close to the
// ground-truth box, with a confidence that drops when the view degrades (classical).
#include <gtest/gtest.h>

#include <memory>

#include "perception/refused_as_bug.h"
#include "silbench/perception/classical_detector.h"
#include "silbench/perception/detector_config.h"
#include "silbench/sim/tube_bench_rig.h"
#include "test_util.h"

namespace silbench::perception {
namespace {

using silbench::testing::LoadBench;
using silbench::testing::RefusedAsBug;

Box Gt(const sim::ObjectTruth& o) {
  return Box{o.bbox_px[0], o.bbox_px[1], o.bbox_px[2], o.bbox_px[3]};
}

// Every tube fully in view (9/10 of it) found with IoU >= 0.8 and a confident score, and no
// detection off the tubes, on blurred, noisy frames of 4, 7 and 10 cm tubes at 0.7 m/s.
void ExpectEveryTubeFound(const std::vector<std::string>& detector_keys) {
  for (const char* d : {"0.04", "0.07", "0.10"}) {
    std::vector<std::string> keys = {std::string("targets.tube.diameter=") + d, "belt.speed=0.7",
                                     "targets.first_x=-1.3"};
    keys.insert(keys.end(), detector_keys.begin(), detector_keys.end());
    const silbench::bench::TubeBenchConfig c = LoadBench(keys);
    sim::TubeBenchRig rig(c.rig, c.seed);
    const std::unique_ptr<Detector> detector = MakeDetector(c.pipeline.detector);
    int checked = 0;
    for (int i = 0; i < 40; ++i) {
      const sim::RigFrame f = rig.NextFrame();
      const auto dets = detector->Detect(f.sensor);
      for (const sim::ObjectTruth& o : f.truth.objects) {
        if (o.visible_fraction < 0.9) continue;  // cut by the image border
        double best = 0.0;
        const Detection* match = nullptr;
        for (const Detection& det : dets) {
          if (IoU(det.box, Gt(o)) > best) {
            best = IoU(det.box, Gt(o));
            match = &det;
          }
        }
        ASSERT_NE(match, nullptr) << detector->Name() << " d=" << d << " frame " << i;
        EXPECT_GE(best, 0.8) << detector->Name() << " d=" << d << " frame " << i;
        EXPECT_GE(match->score, 0.5) << detector->Name() << " d=" << d << " frame " << i;
        ++checked;
      }
      // No detection without a tube under it.
      for (const Detection& det : dets) {
        bool on_tube = false;
        for (const sim::ObjectTruth& o : f.truth.objects) on_tube |= IoU(det.box, Gt(o)) > 0.1;
        EXPECT_TRUE(on_tube) << "false detection, " << detector->Name() << " d=" << d << " frame "
                             << i;
      }
    }
    EXPECT_GT(checked, 20) << d;
  }
}

TEST(ClassicalDetectorTest, FindsEachTubeOnRenderedFrames) { ExpectEveryTubeFound({}); }

// The learned detector shipped in assets/models (kind: onnx with no model given).
TEST(OnnxDetectorTest, ShippedModelFindsEachTubeOnRenderedFrames) {
  ExpectEveryTubeFound({"perception.detector.kind=onnx"});
}

TEST(ClassicalDetectorTest, ConfidenceDropsWithMotionBlur) {
  auto score = [](const std::vector<std::string>& o) {
    // Blur alone: the tube's shadow on the belt would change the box too.
    std::vector<std::string> all = {"targets.first_x=-1.4", "camera.first_frame_time=3.0",
                                    "targets.count=1", "lighting.shadows=false"};
    all.insert(all.end(), o.begin(), o.end());
    const silbench::bench::TubeBenchConfig c = LoadBench(all);
    sim::TubeBenchRig rig(c.rig, c.seed);
    const auto dets = ClassicalDetector().Detect(rig.NextFrame().sensor);
    EXPECT_EQ(dets.size(), 1u);
    return dets.empty() ? 0.0 : dets[0].score;
  };
  const double sharp = score({"belt.speed=1.0", "camera.motion_blur=false"});
  const double blurred =
      score({"belt.speed=1.0", "camera.exposure_ms=30", "camera.blur_subframes=16"});
  EXPECT_LT(blurred, sharp - 0.02);
}

TEST(ClassicalDetectorTest, EmptyBeltGivesNothingAndBadConfigIsRejected) {
  const silbench::bench::TubeBenchConfig c = LoadBench({"targets.count=0"});
  sim::TubeBenchRig rig(c.rig, c.seed);
  EXPECT_TRUE(ClassicalDetector().Detect(rig.NextFrame().sensor).empty());
  ClassicalDetectorConfig bad;
  bad.sat_min = 300;
  const std::string what = RefusedAsBug([&] { ClassicalDetector detector(bad); });
  EXPECT_EQ(what.rfind("invalid ClassicalDetectorConfig: sat_min:", 0), 0u) << what;
}

}  // namespace
}  // namespace silbench::perception
