// The simulated bench: belt friction carries the tubes at belt speed, the laser pulses measure
// their diameter, the encoder reads the belt speed, and runs are deterministic.
#include <gtest/gtest.h>

#include <cmath>

#include "silbench/sim/physics/bench_world.h"
#include "test_util.h"

namespace silbench::sim {
namespace {

using silbench::testing::LoadBench;

double CentreX(const BenchWorld& w, int id) {
  for (const TargetPose& p : w.Snapshot().targets) {
    if (p.id == id) return p.X_WT.translation().x();
  }
  ADD_FAILURE() << "target " << id << " not active";
  return 0.0;
}

// After the ramp a tube moves with the belt: displacement over 1 s equals belt travel within 1 %.
TEST(BeltTest, TubeSpeedEqualsBeltSpeedAfterRamp) {
  for (const char* speed : {"0.3", "0.5", "0.7", "1.0"}) {
    const silbench::bench::TubeBenchConfig c =
        LoadBench({std::string("belt.speed=") + speed, "targets.first_x=-2.2", "targets.count=1"});
    BenchWorld w(c.rig.world, c.seed);
    w.AdvanceTo(SecondsToSimTime(c.rig.world.belt.ramp_time + 0.2));
    const double x0 = CentreX(w, 1);
    const double b0 = w.Snapshot().belt_position;
    w.AdvanceTo(w.time() + SecondsToSimTime(1.0));
    const double dx = CentreX(w, 1) - x0;
    const double db = w.Snapshot().belt_position - b0;
    EXPECT_NEAR(db, c.rig.world.belt.speed, 1e-9) << speed;
    EXPECT_NEAR(dx / 1.0, c.rig.world.belt.speed, 0.01 * c.rig.world.belt.speed)
        << "speed " << speed;
  }
}

// The tube stays upright and on its lane while carried.
TEST(BeltTest, TubeStaysUpright) {
  const silbench::bench::TubeBenchConfig c = LoadBench(
      {"belt.speed=1.0", "targets.first_x=-2.2", "targets.count=1", "targets.tube.diameter=0.04"});
  BenchWorld w(c.rig.world, c.seed);
  w.AdvanceTo(SecondsToSimTime(3.5));
  const BenchSnapshot s = w.Snapshot();
  ASSERT_EQ(s.targets.size(), 1u);
  EXPECT_GT(s.targets[0].X_WT.linear()(2, 2), std::cos(2.0 * 3.14159265 / 180.0));
  EXPECT_NEAR(s.targets[0].X_WT.translation().y(), 0.0, 0.01);
}

// A laser pulse lasts diameter / speed, within the response jitter plus one physics step.
TEST(BeamTest, PulseDurationTimesSpeedEqualsDiameter) {
  for (const char* d : {"0.04", "0.07", "0.10"}) {
    for (const char* v : {"0.3", "0.7"}) {
      const silbench::bench::TubeBenchConfig c =
          LoadBench({std::string("targets.tube.diameter=") + d, std::string("belt.speed=") + v,
                     "targets.first_x=-1.5", "targets.count=2", "beam_sensor.x=0.5"});
      BenchWorld w(c.rig.world, c.seed);
      w.AdvanceTo(SecondsToSimTime(2.0 + 3.5 / c.rig.world.belt.speed + 1.0));
      const auto& edges = w.laser_edges();
      ASSERT_EQ(edges.size(), 4u) << "d=" << d << " v=" << v;
      const double tol =
          (c.rig.world.beam_sensor.jitter_ms * 1e-3 + 1.0 / c.rig.world.physics.rate_hz) *
          c.rig.world.belt.speed;
      for (int k = 0; k < 2; ++k) {
        ASSERT_TRUE(edges[2 * k].high);
        ASSERT_FALSE(edges[2 * k + 1].high);
        const double length =
            SimTimeToSeconds(edges[2 * k + 1].t - edges[2 * k].t) * c.rig.world.belt.speed;
        EXPECT_NEAR(length, c.rig.world.targets.tube.diameter, tol) << "d=" << d << " v=" << v;
      }
      // The rising edge follows the geometric crossing by the response delay (± jitter/2).
      const TargetTruth& gt = w.targets()[0];
      const double lag_ms = (edges[0].t - gt.lead_cross_time) * 1e-6;
      EXPECT_NEAR(lag_ms, c.rig.world.beam_sensor.response_delay_ms,
                  0.5 * c.rig.world.beam_sensor.jitter_ms + 1e3 / c.rig.world.physics.rate_hz);
    }
  }
}

TEST(EncoderTest, ReadsBeltSpeedWithinResolution) {
  const silbench::bench::TubeBenchConfig c = LoadBench({"belt.speed=0.7"});
  BenchWorld w(c.rig.world, c.seed);
  w.AdvanceTo(SecondsToSimTime(3.0));
  const double resolution =
      1.0 / (c.rig.world.encoder.pulses_per_metre * c.rig.world.encoder.window);
  EXPECT_NEAR(w.EncoderSpeed(), 0.7, resolution + 1e-9);
  EXPECT_EQ(w.EncoderCount(),
            static_cast<std::int64_t>(std::floor(w.Snapshot().belt_position * 10000)));
}

TEST(DeterminismTest, SameSeedSameBeamsAndPoses) {
  const silbench::bench::TubeBenchConfig c =
      LoadBench({"belt.speed=0.7", "belt.ripple_amplitude=0.01"});
  BenchWorld a(c.rig.world, c.seed);
  BenchWorld b(c.rig.world, c.seed);
  a.AdvanceTo(SecondsToSimTime(6.0));
  b.AdvanceTo(SecondsToSimTime(6.0));
  ASSERT_EQ(a.beam_edges().size(), b.beam_edges().size());
  ASSERT_GT(a.beam_edges().size(), 4u);
  for (std::size_t i = 0; i < a.beam_edges().size(); ++i) {
    EXPECT_EQ(a.beam_edges()[i].t, b.beam_edges()[i].t);
  }
  const BenchSnapshot sa = a.Snapshot();
  const BenchSnapshot sb = b.Snapshot();
  ASSERT_EQ(sa.targets.size(), sb.targets.size());
  for (std::size_t i = 0; i < sa.targets.size(); ++i) {
    EXPECT_TRUE(sa.targets[i].X_WT.matrix() == sb.targets[i].X_WT.matrix());
  }
}

TEST(DeterminismTest, DifferentSeedChangesJitter) {
  silbench::bench::TubeBenchConfig c = LoadBench();
  BenchWorld a(c.rig.world, c.seed);
  c.seed = 2;
  BenchWorld b(c.rig.world, c.seed);
  a.AdvanceTo(SecondsToSimTime(6.0));  // tube 1 crosses the beams at about 5 s
  b.AdvanceTo(SecondsToSimTime(6.0));
  ASSERT_EQ(a.beam_edges().size(), b.beam_edges().size());
  ASSERT_FALSE(a.beam_edges().empty());
  EXPECT_NE(a.beam_edges()[0].t, b.beam_edges()[0].t);
}

}  // namespace
}  // namespace silbench::sim
