// Slow simulator tests: vehicle counts of the presets at the default frame
// size, and a long run (the world wraps, traffic keeps flowing).
#include <gtest/gtest.h>

#include <algorithm>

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

// Issue 3: urban 10-20 moving vehicles, dense ~40, calm a few; averaged over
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

}  // namespace
}  // namespace aerostack
