// Motion detection acceptance on the simulator (slow): prints registration
// accuracy (image-corner error of the estimated against the exact
// homography), motion cluster recall for moving vehicles (>= 10 km/h,
// visibility >= 0.5, moving for >= 5 frames), spurious clusters per frame,
// split / merge rates and recall by speed band on `urban` and `parked`
// (1280x720, 150 frames, so the test stays under ~60 s in Release;
// ScoreSimulation in motion_acceptance.h scores any length).
// Asserted: no frame unregistered, the figures are finite and in range, and
// the acceptance targets (corner error median < 0.05 px, p99 < 0.3 px, < 0.2
// spurious clusters per frame, recall >= 0.97). Each target is printed as
// "met" / "NOT met"; the figures are in docs/measurements.md.
#include "aerostack/testing/motion_acceptance.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aerostack {
namespace {

using testing::MotionScore;
using testing::ScoreSimulation;

constexpr int kFrames = 150;

// The acceptance targets.
struct Bounds {
  double min_recall10;
  double max_spurious_per_frame;
  double max_corner_median_px;
  double max_corner_p99_px;
};

SimulationOptions Preset(const std::string& name) {
  SimulationOptions o;
  o.preset = name;
  o.width = 1280;
  o.height = 720;
  o.frames = kFrames;
  o.seed = 1;
  return o;
}

void Check(const MotionScore& s, const Bounds& b) {
  std::printf(
      "targets: corner error median < 0.05 px (%s), p99 < 0.3 px (%s), recall >= 0.97 (%s), "
      "spurious < 0.2/frame (%s)\n",
      s.Percentile(0.5) < 0.05 ? "met" : "NOT met", s.Percentile(0.99) < 0.3 ? "met" : "NOT met",
      s.Recall10() >= 0.97 ? "met" : "NOT met", s.SpuriousPerFrame() < 0.2 ? "met" : "NOT met");
  EXPECT_EQ(s.frames, kFrames);
  EXPECT_EQ(s.unregistered, 0);
  EXPECT_TRUE(std::isfinite(s.Percentile(1.0)));
  EXPECT_GT(s.eligible10, 100);
  EXPECT_GE(s.Recall10(), b.min_recall10);
  EXPECT_LT(s.SpuriousPerFrame(), b.max_spurious_per_frame);
  EXPECT_LT(s.Percentile(0.5), b.max_corner_median_px);
  EXPECT_LT(s.Percentile(0.99), b.max_corner_p99_px);
}

TEST(MotionAcceptanceTest, Urban) {
  const MotionScore s = ScoreSimulation(Preset("urban"), RegistrationOptions{}, MotionOptions{});
  s.Print("urban 1280x720");
  Check(s, {0.97, 0.2, 0.05, 0.3});
}

TEST(MotionAcceptanceTest, Parked) {
  const MotionScore s = ScoreSimulation(Preset("parked"), RegistrationOptions{}, MotionOptions{});
  s.Print("parked 1280x720");
  Check(s, {0.97, 0.2, 0.05, 0.3});
}

}  // namespace
}  // namespace aerostack
