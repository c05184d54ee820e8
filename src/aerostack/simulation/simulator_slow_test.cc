// Slow simulator tests: vehicle counts of the presets at the default frame
// size, and a long run (the world wraps, traffic keeps flowing).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <numbers>

#include "aerostack/geometry/box.h"
#include "aerostack/simulation/simulator.h"

namespace aerostack {
namespace {

double MeanMoving(const std::string& preset, int seed, int frames) {
  SimulationOptions o;
  o.preset = preset;
  o.seed = seed;
  o.frames = frames;
  o.jpeg_quality = 0;
  o.noise_sigma = 0;
  o.blur_sigma_px = 0;
  Simulator sim(o);
  SimulatedFrame f;
  int moving = 0, n = 0;
  while (sim.Next(&f)) {
    ++n;
    for (const auto& obj : f.objects) moving += obj.moving && obj.gt.consider;
  }
  return double(moving) / n;
}

// The presets' specification: urban 10-20 moving vehicles, dense ~40, calm a few; averaged over
// seeds because one view may hold one road more or less than another.
TEST(SimulatorSlowTest, PresetVehicleCountsAt1280x720) {
  double urban = 0, dense = 0, calm = 0;
  const int seeds = 4;
  for (int seed = 1; seed <= seeds; ++seed) {
    urban += MeanMoving("urban", seed, 25) / seeds;
    dense += MeanMoving("dense", seed, 25) / seeds;
    calm += MeanMoving("calm", seed, 5) / seeds;
  }
  EXPECT_GE(urban, 10);
  EXPECT_LE(urban, 20);
  EXPECT_GE(dense, 32);
  EXPECT_LE(dense, 48);
  EXPECT_GE(calm, 1);
  EXPECT_LE(calm, 8);
}

TEST(SimulatorSlowTest, LongRunKeepsTrafficFlowing) {
  SimulationOptions o;
  o.preset = "urban";
  o.width = 64;
  o.height = 48;
  o.frames = 4000;  // 160 s: vehicles wrap around the world and the UAV circles
  o.jpeg_quality = 0;
  Simulator sim(o);
  const int vehicles = sim.world_vehicle_count();
  SimulatedFrame f;
  double min_speed = 1e9;
  while (sim.Next(&f)) {
    if (f.index % 500 == 499) min_speed = std::min(min_speed, sim.mean_traffic_speed_kmh());
  }
  EXPECT_EQ(f.index, 3999);
  EXPECT_EQ(sim.world_vehicle_count(), vehicles);
  EXPECT_GT(min_speed, 10.0);  // no gridlock
}

// Options without noise, blur or compression; `adjust` may change more.
std::vector<SimulatedFrame> RunClean(const std::string& preset, int frames, int seed = 1,
                                     void (*adjust)(SimulationOptions*) = nullptr) {
  SimulationOptions o;
  o.preset = preset;
  o.seed = seed;
  o.frames = frames;
  o.jpeg_quality = 0;
  o.noise_sigma = 0;
  o.blur_sigma_px = 0;
  if (adjust) adjust(&o);
  Simulator sim(o);
  std::vector<SimulatedFrame> out;
  SimulatedFrame f;
  while (sim.Next(&f)) {
    f.image.release();  // only the ground truth is needed
    out.push_back(f);
  }
  return out;
}

// Vehicles whose direction of travel changed by more than 45 degrees while
// they were visible and moving (the camera itself turns only ~6 degrees).
int TurnedVehicles(const std::vector<SimulatedFrame>& frames) {
  std::map<int, std::pair<double, double>> first_last;
  for (const auto& f : frames)
    for (const auto& obj : f.objects) {
      if (!obj.moving || obj.gt.visibility < 0.5) continue;
      auto it = first_last.find(obj.gt.id);
      if (it == first_last.end())
        first_last[obj.gt.id] = {obj.heading_rad, obj.heading_rad};
      else
        it->second.second = obj.heading_rad;
    }
  int turned = 0;
  for (const auto& [id, fl] : first_last)
    turned += std::abs(WrapAngle(fl.second - fl.first)) > 45 * std::numbers::pi / 180;
  return turned;
}

TEST(SimulatorSlowTest, TurningPresetTurnsAndOvertakeDoesNot) {
  const int turned = TurnedVehicles(RunClean("turning", 250));
  std::printf("turned vehicles in 250 frames: %d\n", turned);
  EXPECT_GE(turned, 2);
  EXPECT_EQ(TurnedVehicles(RunClean("overtake", 250)), 0);
}

// Moving pairs side by side in the frames: centres less than a car length
// apart along the travel direction, one lane (~3.5 m) across, speeds
// [dv_min, dv_max] km/h apart.
int SideBySidePairs(const std::vector<SimulatedFrame>& frames, double dv_min, double dv_max) {
  const double gsd = SimulationOptions().gsd_m_per_px;
  int pairs = 0;
  for (const auto& f : frames) {
    for (size_t i = 0; i < f.objects.size(); ++i)
      for (size_t j = i + 1; j < f.objects.size(); ++j) {
        const auto& a = f.objects[i];
        const auto& b = f.objects[j];
        if (!a.moving || !b.moving) continue;
        if (std::abs(WrapAngle(a.heading_rad - b.heading_rad)) > 0.2) continue;
        const cv::Point2d d = (b.gt.box.center() - a.gt.box.center()) * gsd;
        const double along =
            std::abs(d.x * std::cos(a.heading_rad) + d.y * std::sin(a.heading_rad));
        const double across =
            std::abs(-d.x * std::sin(a.heading_rad) + d.y * std::cos(a.heading_rad));
        const double dv = std::abs(a.speed_kmh - b.speed_kmh);
        pairs += along < 4.5 && across > 2.5 && across < 4.5 && dv >= dv_min && dv <= dv_max;
      }
  }
  return pairs;
}

TEST(SimulatorSlowTest, OvertakePresetHasSideBySidePairs) {
  EXPECT_GE(SideBySidePairs(RunClean("overtake", 60), 5, 15), 10);
}

// simulation.overtake_relative_kmh sets the pairs' speed gap: at 30 km/h the
// side-by-side pairs are 25-35 km/h apart, and none is at the default 5-15.
TEST(SimulatorSlowTest, OvertakeRelativeSpeedFollowsTheOption) {
  const auto frames =
      RunClean("overtake", 60, 1, [](SimulationOptions* o) { o->overtake_relative_kmh = 30; });
  const int fast = SideBySidePairs(frames, 25, 35);
  const int slow = SideBySidePairs(frames, 5, 15);
  std::printf("side-by-side pairs at 30 km/h: %d 25-35 km/h apart, %d 5-15 km/h apart\n", fast,
              slow);
  EXPECT_GE(fast, 10);
  EXPECT_LT(slow, fast / 4);
}

// Moving vehicles pass within 1.5 m of parked ones.
TEST(SimulatorSlowTest, ParkedPresetHasMovingCarsNextToParkedOnes) {
  auto close_passes = [](const std::vector<SimulatedFrame>& frames) {
    int n = 0;
    for (const auto& f : frames)
      for (const auto& a : f.objects)
        for (const auto& b : f.objects) {
          if (!a.moving || b.moving || b.speed_kmh > 0) continue;
          const Box grown = Pad(b.gt.box, 1.5 / 0.3);
          n += IntersectionArea(grown, a.gt.box) > 0;
        }
    return n;
  };
  const int parked = close_passes(RunClean("parked", 60));
  EXPECT_GE(parked, 20);
  EXPECT_GT(parked, close_passes(RunClean("calm", 60)));
}

}  // namespace
}  // namespace aerostack
