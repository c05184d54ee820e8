// The simulated world of simulator.h: road grid, static ground texture,
// traffic (Intelligent Driver Model, traffic lights, turns) and occluders.
// Everything is in metres (x right, y down) and seconds. Internal to the
// simulation stage.
//
// Traffic model: Treiber, Hennecke, Helbing 2000 (IDM) with a_max = 1.5 m/s^2,
// b = 2.5 m/s^2, s0 = 2 m, T = 1.2 s (their city-traffic values). Turns are
// quarter circles tangent to both lanes; vehicles slow to 20 km/h before a
// turn. Right-hand traffic, lanes 3.5 m wide, 2 per direction.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "aerostack/io/ground_truth.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/random.h"

namespace aerostack::simulation {

using aerostack::Rng;  // util/random.h

// Scene parameters after applying the preset and the option overrides.
struct SceneParams {
  double traffic_per_km = 3.0;
  double turn_probability = 0.25;
  double two_wheeler_fraction = 0.08;
  double parked_per_100m = 1.5;
  double trees_per_100m = 1.5;
  double tree_radius_min_m = 2.5, tree_radius_max_m = 5.0;
  double tree_offset_m = 9.0;  // tree centre from the road centre line
  int power_lines = 2;
  int bridges = 1;
  bool markings = true;
  bool cobblestone_roads = false;
  bool textured_blocks = true;  // buildings, lots, plazas (else meadow)
  // Meadow between the roads when !textured_blocks: grey-level std. dev. of
  // its patchy vegetation (cells of ~1 m and ~4 m) and shrubs per 100 m^2.
  // Real ground at 0.3 m/px is never featureless; a flat grey meadow made
  // the frame-to-frame homography rest on ~100 road corners.
  double meadow_contrast = 9;
  double shrubs_per_100m2 = 1.0;
  bool overtaking_pairs = false;
  double overtake_relative_kmh = 10;  // centre of the pair's desired speed gap
  double parked_touching_fraction = 0.25;
  double ground_noise = 6;  // grey levels of fine ground texture
  // Building heights are drawn in [6, 20] m times this.
  double building_height_scale = 1;
  // Buildings stand up from the ground (walls and a raised roof, seen with
  // parallax from a camera at a finite altitude) instead of being painted
  // flat into the ground texture.
  bool tall_buildings = false;
  double camera_tilt_deg = 0;  // camera tilt from nadir, degrees
};
SceneParams ResolveScene(const SimulationOptions& options);

constexpr double kLaneWidthM = 3.5;
constexpr double kRoadHalfWidthM = 2 * kLaneWidthM;

struct Lane {
  cv::Point2d origin, dir;  // centre line: origin + s * dir, s in [0, length)
  double length = 0;
  int road = 0;                         // index into World::roads
  int k = 0;                            // 0 = inner (left) lane, 1 = outer (right) lane
  std::vector<double> crossings;        // s of the crossing roads' centre lines
  std::vector<int> crossing_roads;      // the crossing roads
  std::vector<int> crossing_junctions;  // index into World::junctions
};

struct Road {
  bool horizontal = true;
  double position = 0;              // y (horizontal) or x (vertical) of the centre line
  int lanes[4] = {-1, -1, -1, -1};  // [direction 0: +axis, 1: -axis][k]
};

struct Junction {
  double phase_s = 0;  // offset of its light cycle
};

struct VehicleLook {
  ObjectClass object_class = ObjectClass::kCar;
  double length = 4.5, width = 1.8;  // m
  uint8_t body = 200, roof = 190, glass = 40;
  bool two_wheeler = false;
};

struct Vehicle {
  int id = 0;
  VehicleLook look;
  bool parked = false;
  cv::Point2d pos;            // body centre
  cv::Point2d heading{1, 0};  // unit direction of travel
  double speed = 0;           // m/s
  double desired_speed = 0;
  double lateral = 0;  // offset to the right of the lane centre (two-wheelers)
  // Lane following.
  int lane = -1;
  double s = 0;
  int decided_crossing = -1;  // crossing index whose turn decision is made
  bool will_turn = false;
  // Turning.
  bool turning = false;
  int target_lane = -1;
  cv::Point2d arc_center, arc_d1, arc_d2;
  double arc_radius = 0, arc_theta = 0, exit_s = 0;
};

// A convex outline drawn above the vehicles, with details inside it.
struct Occluder {
  std::vector<cv::Point2d> outline;  // world metres, convex
  uint8_t grey = 60;
  struct Detail {
    std::vector<cv::Point2d> polygon;  // inside the outline
    uint8_t grey;
  };
  std::vector<Detail> details;
  cv::Rect2d bounds;
};

// A building of a block (PaintBlock): its footprint is painted into the
// ground texture as the roof seen from straight above; with
// SceneParams::tall_buildings the simulator raises that roof to height_m.
struct Building {
  cv::Rect2d footprint;  // world metres, axis-aligned
  double height_m = 10;
  uint8_t wall_grey = 100;
};

class World {
 public:
  // A square world of side size_m; the texture has px_per_m pixels per metre.
  World(const SimulationOptions& options, const SceneParams& scene, double size_m, double px_per_m,
        Rng* rng);
  // Advances the traffic by dt seconds; t is the time at the end of the step.
  void Step(double dt, double t);

  double size_m() const { return size_m_; }
  double px_per_m() const { return px_per_m_; }
  const cv::Mat& texture() const { return texture_; }
  const std::vector<Vehicle>& vehicles() const { return vehicles_; }
  const std::vector<Occluder>& occluders() const { return occluders_; }
  const std::vector<Building>& buildings() const { return buildings_; }
  // Vehicle outline in world metres (convex, 4..8 corners) and its details.
  static void BodyOutline(const Vehicle& v, std::vector<cv::Point2d>* outline);
  // Roof, windows and cargo box (inside the outline), painted over the body.
  static void BodyDetails(const Vehicle& v, std::vector<Occluder::Detail>* details);
  // Height used for the vehicle's shadow (m).
  static double BodyHeight(const Vehicle& v);
  static cv::Point2d SunShadowPerM();

 private:
  void BuildRoads(Rng* rng);
  void PaintGround(Rng* rng);
  void PaintRoads(Rng* rng);
  void PaintBlock(const cv::Rect2d& block, Rng* rng);
  void PaintMeadow(Rng* rng);
  void PlaceParked(Rng* rng);
  void PlaceTraffic(Rng* rng);
  void PlaceOccluders(Rng* rng);
  VehicleLook RandomLook(Rng* rng, bool allow_two_wheeler, bool allow_large);
  bool GreenFor(int junction, bool horizontal, double t) const;
  void StartTurn(Vehicle* v, int crossing);
  void PlaceOnLane(Vehicle* v) const;

  SimulationOptions options_;
  SceneParams scene_;
  double size_m_, px_per_m_;
  cv::Mat texture_;
  std::vector<Road> roads_;
  std::vector<Lane> lanes_;
  std::vector<Junction> junctions_;
  std::vector<Vehicle> vehicles_;
  std::vector<Occluder> occluders_;
  std::vector<Building> buildings_;
  std::vector<std::vector<std::pair<double, int>>> lane_order_;  // per-step scratch
  Rng decisions_;
  uint8_t asphalt_ = 95;
};

}  // namespace aerostack::simulation
