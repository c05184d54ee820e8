#include "aerostack/motion/motion_detector.h"

#include <gtest/gtest.h>

#include <cmath>

#include "aerostack/testing/motion_acceptance.h"
#include "aerostack/testing/synthetic_scene.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

using testing::SceneVehicle;
using testing::SyntheticScene;

constexpr double kGsd = 0.3, kFps = 25.0;

// Three 20x10 px cars driving at 0.3, 1 and 2 px/frame (~8, 27 and 54 km/h)
// under a drifting, rotating camera.
SyntheticScene CarScene() {
  std::vector<SceneVehicle> cars = {
      {{300, 250}, {0.3, 0.0}}, {{450, 420}, {-1.0, 0.0}}, {{560, 300}, {1.2, 1.6}}};
  return SyntheticScene(SyntheticScene::Texture({900, 700}, 5, 2.0), {480, 360}, {0.8, -0.5}, 0.001,
                        1.0, cars, 2);
}

Box CarBox(cv::Point2d centre, double pad) {
  return Box{centre.x - 10 - pad, centre.y - 10 - pad, 20 + 2 * pad, 20 + 2 * pad};
}

TEST(MotionDetectorTest, FindsSlowAndFastCarsUnderCameraMotion) {
  const SyntheticScene scene = CarScene();
  RegistrationOptions reg;
  reg.max_features = 3000;
  MotionOptions motion;
  MotionDetector detector(reg, motion, kGsd, kFps);
  EXPECT_NEAR(detector.min_speed_px_per_frame(), 5 / 3.6 / 25 / 0.3, 1e-12);
  EXPECT_NEAR(detector.cluster_distance_px(), 2.5 / 0.3, 1e-12);
  MotionFrame out;
  int spurious = 0;
  for (int t = 0; t < 30; ++t) {
    const auto frame = scene.Render(t);
    detector.Process(frame.image, &out);
    EXPECT_EQ(out.frame_index, t);
    if (t > 0) {
      ASSERT_TRUE(out.registered) << t;
    }
    for (const auto& v : out.vectors) {
      EXPECT_TRUE(std::isfinite(v.velocity.x) && std::isfinite(v.velocity.y));
      EXPECT_GE(v.track_length, motion.min_track_frames);
    }
    for (const auto& c : out.clusters) {
      bool on_car = false;
      for (const auto& centre : frame.vehicle_centres) on_car |= IoU(c.box, CarBox(centre, 3)) > 0;
      spurious += !on_car;
      ASSERT_GE(c.members.size(), 3u);
      EXPECT_TRUE(c.roi.Contains(c.oriented.center));
      EXPECT_NEAR(c.roi.length, c.oriented.length + 2 * 2.5 / kGsd, 1e-9);
      EXPECT_NEAR(c.roi.width, c.oriented.width + 2 * 0.5 / kGsd, 1e-9);
      EXPECT_GE(c.roi_box.x, 0);
      EXPECT_LE(c.roi_box.right(), 480);
      for (int m : c.members) {
        EXPECT_EQ(out.vectors[m].cluster, &c - out.clusters.data());
        EXPECT_NEAR(WrapAngle(out.vectors[m].direction_rad - c.direction_rad), 0, 1e-9);
      }
    }
    if (t < 8) continue;
    for (size_t k = 0; k < frame.vehicle_centres.size(); ++k) {
      const Box car = CarBox(frame.vehicle_centres[k], 2);
      const MotionCluster* found = nullptr;
      int most_inside = 2;
      for (const auto& c : out.clusters) {
        int inside = 0;
        for (int m : c.members) inside += car.Contains(out.vectors[m].position);
        if (inside > most_inside) {
          found = &c;
          most_inside = inside;
        }
      }
      ASSERT_NE(found, nullptr) << "car " << k << " frame " << t;
      // Background features at the car's front and back are partly dragged
      // along by the car, which biases the median towards slower speeds.
      EXPECT_LT(cv::norm(found->velocity - frame.vehicle_velocities[k]), 0.25)
          << "car " << k << " frame " << t << " " << found->velocity << " vs "
          << frame.vehicle_velocities[k];
    }
  }
  EXPECT_LE(spurious, 2);
}

TEST(MotionDetectorTest, UnregisteredFrameHasNoMotion) {
  const SyntheticScene scene = CarScene();
  RegistrationOptions reg;
  reg.max_features = 1500;
  MotionDetector detector(reg, MotionOptions{}, kGsd, kFps);
  MotionFrame out;
  for (int t = 0; t < 10; ++t) detector.Process(scene.Render(t).image, &out);
  EXPECT_TRUE(out.registered);
  EXPECT_FALSE(out.vectors.empty());
  detector.Process(SyntheticScene::Texture({480, 360}, 77, 1.0), &out);
  EXPECT_FALSE(out.registered);
  EXPECT_TRUE(out.vectors.empty());
  EXPECT_TRUE(out.clusters.empty());
  EXPECT_TRUE(out.stationary.empty());
  detector.Reset();
  detector.Process(scene.Render(10).image, &out);
  EXPECT_FALSE(out.registered);
  detector.Process(scene.Render(11).image, &out);
  EXPECT_TRUE(out.registered);
  EXPECT_TRUE(out.vectors.empty());  // tracks are too young
}

TEST(MotionDetectorTest, VelocityConsistencyComparesTheTwoParts) {
  // Steady 0.3 px/frame over n = 10 frames (h = 5): both parts agree.
  const cv::Point2d start(100, 50), steady_mid(101.5, 50), now(103, 50);
  EXPECT_TRUE(ResidualVelocityConsistent(start, steady_mid, now, 10, 5, 0.01));
  // A feature that stood still and then slid 3 px in 5 frames: older part 0,
  // newer part 0.6 px/frame, speed 0.3 -> difference = 2 x the speed.
  const cv::Point2d still_mid = start;
  EXPECT_FALSE(ResidualVelocityConsistent(start, still_mid, now, 10, 5, 1.9));
  EXPECT_TRUE(ResidualVelocityConsistent(start, still_mid, now, 10, 5, 2.1));
  // Unequal parts (n = 9, h = 4): older 5 px / 5 frames = (1, 0), newer
  // 4 px / 4 frames = (0, 1); difference sqrt(2), speed |(5, 4)| / 9.
  const cv::Point2d a(0, 0), mid(5, 0), b(5, 4);
  const double ratio = std::sqrt(2.0) / (std::hypot(5.0, 4.0) / 9.0);
  EXPECT_FALSE(ResidualVelocityConsistent(a, mid, b, 9, 4, ratio * 0.99));
  EXPECT_TRUE(ResidualVelocityConsistent(a, mid, b, 9, 4, ratio * 1.01));
}

TEST(MotionDetectorTest, BadArgumentsThrowErrors) {
  RegistrationOptions reg;
  MotionOptions motion;
  EXPECT_THROW(MotionDetector(reg, motion, 0.0, kFps), Error);
  EXPECT_THROW(MotionDetector(reg, motion, kGsd, std::nan("")), Error);
  motion.residual_frames = reg.history_frames;
  EXPECT_THROW(MotionDetector(reg, motion, kGsd, kFps), Error);
  motion = {};
  motion.max_speed_kmh = 1.0;
  EXPECT_THROW(MotionDetector(reg, motion, kGsd, kFps), Error);
}

TEST(MotionDetectorTest, ParallaxTestTakesResidualsAlongTheGroundMotionForStructure) {
  const double cos15 = std::cos(15 * 3.14159265358979 / 180);
  const cv::Point2d ground(10, 0);
  EXPECT_TRUE(IsParallax({2, 0}, ground, cos15, 0.3));     // along it, 0.2 of it
  EXPECT_TRUE(IsParallax({2, 0.5}, ground, cos15, 0.3));   // 14 degrees off
  EXPECT_FALSE(IsParallax({2, 0.6}, ground, cos15, 0.3));  // 16.7 degrees off
  EXPECT_FALSE(IsParallax({-2, 0}, ground, cos15, 0.3));   // against it: a vehicle
  EXPECT_FALSE(IsParallax({0, 2}, ground, cos15, 0.3));    // across it
  EXPECT_FALSE(IsParallax({3.5, 0}, ground, cos15, 0.3));  // faster than 0.3 of it
  EXPECT_FALSE(IsParallax({1, 0}, {0, 0}, cos15, 0.3));    // the ground stands still
}

// Buildings 12-40 m tall under a camera flying past them at 200 m altitude
// (the simulator's oblique preset): their walls and roofs move against the
// ground and, without the parallax test, give spurious motion clusters
// (17.9 per frame); the test removes a third of them (11.8; the rest lie on
// occlusion edges, where a corner of roof and ground slides along the edge,
// and on ground the registration, pulled by the buildings, leaves off by
// 0.3 px per frame) and keeps the vehicles.
TEST(MotionDetectorTest, BuildingsSeenWithParallaxGiveFewerSpuriousClusters) {
  SimulationOptions sim;
  sim.preset = "oblique";
  sim.width = 960;
  sim.height = 540;
  sim.frames = 80;
  sim.gsd_m_per_px = 0.2;
  sim.seed = 1;
  MotionOptions off;
  off.parallax_angle_deg = 0;
  const testing::MotionScore with =
      testing::ScoreSimulation(sim, RegistrationOptions{}, MotionOptions{});
  const testing::MotionScore without = testing::ScoreSimulation(sim, RegistrationOptions{}, off);
  ASSERT_GT(without.eligible10, 50);
  EXPECT_GT(without.SpuriousPerFrame(), 1.0);
  EXPECT_LT(with.SpuriousPerFrame(), 0.8 * without.SpuriousPerFrame());
  EXPECT_GT(with.Recall10(), without.Recall10() - 0.02);
  std::printf("spurious clusters per frame %.2f / %.2f, recall %.3f / %.3f (test on / off)\n",
              with.SpuriousPerFrame(), without.SpuriousPerFrame(), with.Recall10(),
              without.Recall10());
}

}  // namespace
}  // namespace aerostack
