#include "aerostack/simulation/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <vector>

namespace aerostack::simulation {
namespace {

constexpr double kWorldM = 400;  // world side, m
constexpr double kPxPerM = 2;    // texture resolution of the test worlds
constexpr double kEpsM = 1e-9;

World MakeWorld(const SimulationOptions& options, uint64_t seed) {
  Rng rng(seed);
  return World(options, ResolveScene(options), kWorldM, kPxPerM, &rng);
}

double SpeedKmh(const Vehicle& v) { return v.speed * 3.6; }

TEST(SceneParamsTest, PresetsSetTheirValuesAndOptionsOverrideThem) {
  SimulationOptions options;
  options.preset = "calm";
  SceneParams calm = ResolveScene(options);
  EXPECT_EQ(calm.traffic_per_km, 1.0);
  EXPECT_FALSE(calm.markings);
  EXPECT_FALSE(calm.textured_blocks);
  EXPECT_EQ(calm.bridges, 0);
  options.traffic_per_km = 7;
  options.trees_per_100m = 2;
  calm = ResolveScene(options);
  EXPECT_EQ(calm.traffic_per_km, 7.0);
  EXPECT_EQ(calm.trees_per_100m, 2.0);
  options = SimulationOptions{};
  options.preset = "overtake";
  const SceneParams overtake = ResolveScene(options);
  EXPECT_TRUE(overtake.overtaking_pairs);
  EXPECT_EQ(overtake.turn_probability, 0.0);
  EXPECT_EQ(overtake.overtake_relative_kmh, options.overtake_relative_kmh);
  // Urban is the defaults of SceneParams.
  options.preset = "urban";
  const SceneParams urban = ResolveScene(options), defaults;
  EXPECT_EQ(urban.traffic_per_km, defaults.traffic_per_km);
  EXPECT_EQ(urban.parked_per_100m, defaults.parked_per_100m);
}

TEST(VehicleShapeTest, OutlinesSpanExactlyTheVehiclesLengthAndWidth) {
  for (ObjectClass c : {ObjectClass::kCar, ObjectClass::kVan, ObjectClass::kTruck,
                        ObjectClass::kBus, ObjectClass::kMotorcycle}) {
    Vehicle v;
    v.look.object_class = c;
    v.look.length = 6;
    v.look.width = 2;
    v.pos = {50, 20};
    const double angle = 0.7;
    v.heading = {std::cos(angle), std::sin(angle)};
    std::vector<cv::Point2d> outline;
    World::BodyOutline(v, &outline);
    ASSERT_GE(outline.size(), 4u);
    // In the vehicle's frame: along in [-3, 3], across in [-1, 1], both
    // extremes reached.
    double min_a = 1e9, max_a = -1e9, min_b = 1e9, max_b = -1e9;
    for (const cv::Point2d& p : outline) {
      const cv::Point2d d = p - v.pos;
      const double a = d.x * v.heading.x + d.y * v.heading.y;
      const double b = -d.x * v.heading.y + d.y * v.heading.x;
      min_a = std::min(min_a, a);
      max_a = std::max(max_a, a);
      min_b = std::min(min_b, b);
      max_b = std::max(max_b, b);
    }
    EXPECT_NEAR(max_a, 3, 1e-9);
    EXPECT_NEAR(min_a, -3, 1e-9);
    EXPECT_NEAR(max_b, 1, 1e-9);
    EXPECT_NEAR(min_b, -1, 1e-9);
    // Convex, all turns the same way.
    double sign = 0;
    for (size_t i = 0; i < outline.size(); ++i) {
      const cv::Point2d e1 = outline[(i + 1) % outline.size()] - outline[i];
      const cv::Point2d e2 = outline[(i + 2) % outline.size()] - outline[(i + 1) % outline.size()];
      const double cross = e1.x * e2.y - e1.y * e2.x;
      if (sign == 0) sign = cross > 0 ? 1 : -1;
      EXPECT_GT(cross * sign, 0) << "corner " << i;
    }
    std::vector<Occluder::Detail> details;
    World::BodyDetails(v, &details);
    EXPECT_FALSE(details.empty());
  }
}

TEST(WorldTest, SameSeedSameWorldOtherSeedOtherWorld) {
  SimulationOptions options;
  const World a = MakeWorld(options, 11), b = MakeWorld(options, 11), c = MakeWorld(options, 12);
  ASSERT_EQ(a.texture().size(), cv::Size(800, 800));
  EXPECT_EQ(cv::norm(a.texture(), b.texture(), cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a.texture(), c.texture(), cv::NORM_L1), 0);
  ASSERT_EQ(a.vehicles().size(), b.vehicles().size());
  for (size_t i = 0; i < a.vehicles().size(); ++i) {
    EXPECT_EQ(a.vehicles()[i].pos, b.vehicles()[i].pos);
  }
}

TEST(WorldTest, TrafficStaysOnAxisAlignedLanesWithinTheSpeedCapAndKeepsItsGaps) {
  SimulationOptions options;
  options.preset = "dense";
  options.turn_probability = 0;  // vehicles stay on their lane
  World world = MakeWorld(options, 5);
  const double dt = 1.0 / options.fps;
  const double cap_kmh = 60;  // no desired speed above it (world.h)
  for (int step = 1; step <= 250; ++step) {
    world.Step(dt, step * dt);
    // Vehicles keep a lane: heading along an axis; group them by the
    // lane line they drive on (rounded perpendicular coordinate).
    std::map<std::pair<int, long>, std::vector<const Vehicle*>> lanes;
    int moving = 0;
    for (const Vehicle& v : world.vehicles()) {
      if (v.parked) continue;
      ++moving;
      ASSERT_NEAR(std::abs(v.heading.x) + std::abs(v.heading.y), 1.0, kEpsM);
      ASSERT_GE(v.speed, 0);
      ASSERT_LE(SpeedKmh(v), cap_kmh + 1e-6);
      if (v.look.two_wheeler) continue;
      const int axis =
          std::abs(v.heading.x) > 0.5 ? (v.heading.x > 0 ? 0 : 1) : (v.heading.y > 0 ? 2 : 3);
      const double across = axis < 2 ? v.pos.y : v.pos.x;
      lanes[{axis, std::lround(across * 10)}].push_back(&v);
    }
    ASSERT_GT(moving, 10);
    // Along each lane, consecutive bodies do not overlap (IDM keeps a gap),
    // except across the lane's wrap-around at the world border.
    for (auto& [key, list] : lanes) {
      const bool along_x = key.first < 2;
      std::sort(list.begin(), list.end(), [&](const Vehicle* p, const Vehicle* q) {
        return along_x ? p->pos.x < q->pos.x : p->pos.y < q->pos.y;
      });
      for (size_t i = 0; i + 1 < list.size(); ++i) {
        const Vehicle& p = *list[i];
        const Vehicle& q = *list[i + 1];
        const double centre_gap = along_x ? q.pos.x - p.pos.x : q.pos.y - p.pos.y;
        const double gap = centre_gap - 0.5 * (p.look.length + q.look.length);
        EXPECT_GT(gap, 0) << "step " << step << " vehicles " << p.id << ", " << q.id;
      }
    }
  }
}

}  // namespace
}  // namespace aerostack::simulation
