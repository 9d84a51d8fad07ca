// The shipped litchi model (assets/models/litchi_seg.onnx) on the emulator's own renders, as the
// litchi commands run it by default: it finds the clusters of an orchard tree at 2.8 m on the
// pre-positioning rig's left image, and its fruit masks on the RGB-D drive's view lie on true
// fruits. The bounds are measured values with a margin (seed 1's tree), not the truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/sensor_frame.h"
#include "silbench/perception/detector_config.h"
#include "silbench/perception/onnx_segmenter.h"
#include "silbench/sim/litchi_rig.h"
#include "silbench/sim/litchi_stage.h"
#include "test_util.h"

namespace silbench {
namespace {

using silbench::testing::SourceDir;

double BoxIoU(const perception::Box& a, const double b[4]) {
  const double w = std::min(a.x1, b[2]) - std::max(a.x0, b[0]);
  const double h = std::min(a.y1, b[3]) - std::max(a.y0, b[1]);
  if (w <= 0 || h <= 0) return 0.0;
  const double inter = w * h;
  return inter / (a.area() + (b[2] - b[0]) * (b[3] - b[1]) - inter);
}

struct Tree {
  bench::LitchiBenchConfig config;
  std::unique_ptr<sim::LitchiStage> stage;
};

Tree SettledTree() {
  Tree t;
  t.config = bench::LoadLitchiScene(SourceDir() + "/scenes/litchi_orchard.yaml", {});
  t.stage = std::make_unique<sim::LitchiStage>(t.config.world, t.config.orchard, 1);
  t.stage->Settle();
  return t;
}

TEST(LitchiModelTest, TheShippedModelFindsTheClustersOfATreeAtThreeMetres) {
  const Tree t = SettledTree();
  ASSERT_EQ(t.config.preposition.detector.kind, perception::DetectorKind::kOnnx);
  sim::LitchiRig rig(t.config.rig, 1);
  const sim::StereoFrame f = rig.RenderStereo(t.stage->Scene(), 1, /*right=*/false);
  SensorFrame frame;
  frame.rgb = f.left;
  frame.camera = f.left_camera;
  const auto detector = perception::MakeDetector(t.config.preposition.detector);
  const std::vector<perception::Detection> found = detector->Detect(frame);
  int clusters = 0, matched = 0, stray = 0;
  for (const sim::ClusterViewTruth& c : f.left_clusters) {
    int visible = 0;
    for (const sim::FruitView& v : c.fruits) visible += v.visible_pixels;
    if (!c.cluster_visible || visible < 2000) continue;  // ~1.5 fruits at 2.8 m
    ++clusters;
    const bool hit = std::any_of(found.begin(), found.end(), [&](const perception::Detection& d) {
      return BoxIoU(d.box, c.box_px) >= 0.5;
    });
    matched += hit;
  }
  for (const perception::Detection& d : found) {
    EXPECT_EQ(d.class_id, bench::kShippedLitchiClusterClass);
    const bool on_cluster =
        std::any_of(f.left_clusters.begin(), f.left_clusters.end(),
                    [&](const sim::ClusterViewTruth& c) { return BoxIoU(d.box, c.box_px) >= 0.3; });
    stray += !on_cluster && d.score >= 0.5;
  }
  std::printf("clusters in view %d, matched at IoU 0.5: %d, detections %zu, stray %d\n", clusters,
              matched, found.size(), stray);
  ASSERT_GE(clusters, 4);
  EXPECT_GE(matched, clusters - 1);
  EXPECT_LE(stray, 1);
}

TEST(LitchiModelTest, TheShippedSegmentersFruitMasksLieOnTrueFruits) {
  const Tree t = SettledTree();
  ASSERT_EQ(t.config.picking.segmenter_kind, perception::SegmenterKind::kOnnx);
  sim::LitchiRig rig(t.config.rig, 1);
  const Eigen::Vector3d& centre = t.config.orchard.crown_centre;
  rig.SetRgbdPosition(
      {centre.x(), centre.y() - t.config.fruit_track.distance, t.config.fruit_track.height});
  const sim::RgbdFrame f = rig.RenderRgbd(t.stage->Scene(), 1);
  const perception::OnnxSegmenter segmenter(t.config.picking.segmenter);
  const std::vector<perception::SegmentedInstance> found = segmenter.Segment(f.rgb);
  // Every fruit's visible pixels by instance id.
  std::map<int, int> fruit_pixels;
  for (std::uint16_t id : f.truth.ids.data)
    if (id > 0 && id < sim::kStemInstanceId) ++fruit_pixels[id];
  int on_fruit = 0;
  std::map<int, bool> seen;
  for (const perception::SegmentedInstance& s : found) {
    std::map<int, int> votes;
    for (int p : s.mask.pixels) ++votes[f.truth.ids.data[static_cast<std::size_t>(p)]];
    const auto best =
        std::max_element(votes.begin(), votes.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; });
    const int id = best->first;
    if (id <= 0 || id >= sim::kStemInstanceId) continue;
    // Mask IoU with the fruit's visible pixels.
    const double inter = best->second;
    const double iou =
        inter / (static_cast<double>(s.mask.pixels.size()) + fruit_pixels[id] - inter);
    if (iou >= 0.5) {
      ++on_fruit;
      seen[id] = true;
    }
  }
  int fruits = 0, recalled = 0;
  for (const auto& [id, pixels] : fruit_pixels) {
    if (pixels < 400) continue;  // a fruit of ~36 px across mostly in view
    ++fruits;
    recalled += seen.count(id) ? 1 : 0;
  }
  std::printf("instances %zu, on a fruit at mask IoU 0.5: %d; fruits of 400+ px %d, found %d\n",
              found.size(), on_fruit, fruits, recalled);
  // Measured on seed 1's grown tree in the real look: 12 of 21 masks on a fruit at mask IoU 0.5,
  // 11 of 13 fruits found (on the reference tree and look of before: 33 of 39, 26 of 29).
  ASSERT_GE(fruits, 10);
  EXPECT_GE(on_fruit, static_cast<int>(0.5 * static_cast<double>(found.size())));
  EXPECT_GE(recalled, static_cast<int>(0.75 * fruits));
}

}  // namespace
}  // namespace silbench
