// Traffic: placement of parked and moving vehicles, and the Intelligent
// Driver Model step (world.h).
#include "aerostack/simulation/world_internal.h"

namespace aerostack::simulation {

using namespace world_internal;  // NOLINT(google-build-using-namespace)

namespace {

// Intelligent Driver Model (Treiber, Hennecke, Helbing 2000), their
// city-traffic parameters: maximum acceleration and comfortable deceleration
// (m/s^2), minimum gap (m) and time gap (s).
constexpr double kMaxAccel = 1.5, kComfortDecel = 2.5, kMinGap = 2.0, kTimeGap = 1.2;
// IDM guards: desired speed (m/s) and gap (m) below which the formula would
// divide by ~0.
constexpr double kMinDesiredSpeed = 0.1, kMinIdmGap = 0.1;
// Hardest braking in m/s^2: on a lane (emergency) and in a turn.
constexpr double kMaxLaneDecel = 9.0, kMaxTurnDecel = 3.0;
// Speed through a turn, m/s (20 km/h), and the distance before the turn
// entry from which a turning vehicle slows to it, m.
constexpr double kTurnSpeed = 20 / 3.6;
constexpr double kTurnSlowdownM = 40;
// A red light holds a vehicle whose front is at most this far past the stop
// line, m (closer ones clear the junction).
constexpr double kStopLineSlackM = 0.5;
// Speed caps, km/h: the posted limit used for desired speeds, and any car's.
constexpr double kMaxLimitKmh = 60.0;
constexpr double kMaxDesiredSpeedKmh = 60;
// Bicycles' desired speed range, km/h.
constexpr double kBicycleMinKmh = 12, kBicycleMaxKmh = 20;
// Desired speed as a fraction of the limit, and the initial speed as a
// fraction of the desired one.
constexpr double kDesiredMinFraction = 0.6, kDesiredMaxFraction = 1.1;
constexpr double kInitialMinFraction = 0.3;
// Moving vehicles are placed at least this far apart along a lane, m.
constexpr double kMinPlacementGapM = 14;
// Overtaking pairs: the partner's desired speed gap spreads +- this around
// overtake_relative_kmh, and it starts within +- kPairOffsetM alongside.
constexpr double kPairSpreadKmh = 2, kPairOffsetM = 3;
constexpr double kMinPartnerSpeed = 3.0;  // m/s
// Two-wheelers ride this far inside the right edge of their lane, m.
constexpr double kTwoWheelerKerbM = 0.7;
// Parking along the kerb: slot length (m), clearance to the road edge (m).
constexpr double kParkingSlotM = 6.5;
constexpr double kParkingClearanceM = 0.2;

}  // namespace

void World::PlaceParked(Rng* rng) {
  const double slot = kParkingSlotM;
  const double p_slot = std::min(1.0, scene_.parked_per_100m * slot / 100.0);
  for (const Road& r : roads_) {
    std::vector<double> cross;
    for (const Road& c : roads_)
      if (c.horizontal != r.horizontal) cross.push_back(c.position);
    for (double side : {-1.0, 1.0}) {
      for (double p = 5; p < size_m_ - 5; p += slot) {
        bool near = false;
        for (double c : cross) near = near || std::abs(p - c) < kSidewalkEdgeM + 6;
        if (near || !rng->Chance(p_slot)) continue;
        Vehicle v;
        v.parked = true;
        v.look = RandomLook(rng, false, true);
        if (v.look.length > 6.5 && !rng->Chance(0.3)) v.look = RandomLook(rng, false, false);
        double offset =
            kRoadHalfWidthM + kParkingClearanceM + 0.5 * v.look.width + rng->Uniform(0, 0.4);
        if (rng->Chance(scene_.parked_touching_fraction))
          offset = kRoadHalfWidthM + 0.5 * v.look.width - rng->Uniform(0.2, 0.7);
        const cv::Point2d along = r.horizontal ? cv::Point2d(-side, 0) : cv::Point2d(0, side);
        v.heading = along;
        v.pos = r.horizontal ? cv::Point2d(p + rng->Uniform(-0.5, 0.5), r.position + side * offset)
                             : cv::Point2d(r.position + side * offset, p + rng->Uniform(-0.5, 0.5));
        v.id = static_cast<int>(vehicles_.size()) + 1;
        vehicles_.push_back(v);
      }
    }
  }
}

void World::PlaceTraffic(Rng* rng) {
  const double limit = std::min(kMaxLimitKmh, options_.speed_limit_kmh) / 3.6;
  for (int l = 0; l < static_cast<int>(lanes_.size()); ++l) {
    const Lane& lane = lanes_[l];
    if (scene_.overtaking_pairs && lane.k == 1) continue;  // placed with the inner lane
    const int n = static_cast<int>(
        std::lround(scene_.traffic_per_km * lane.length / 1000.0 * rng->Uniform(0.8, 1.2)));
    std::vector<double> ss(n);
    for (double& s : ss) s = rng->Uniform(0, lane.length);
    std::sort(ss.begin(), ss.end());
    double last = -1e9;
    for (double s : ss) {
      if (s - last < kMinPlacementGapM) continue;
      last = s;
      Vehicle v;
      v.look = RandomLook(rng, true, true);
      v.lane = l;
      v.s = s;
      v.desired_speed = v.look.object_class == ObjectClass::kBicycle
                            ? rng->Uniform(kBicycleMinKmh, kBicycleMaxKmh) / 3.6
                            : limit * rng->Uniform(kDesiredMinFraction, kDesiredMaxFraction);
      v.desired_speed = std::min(v.desired_speed, kMaxDesiredSpeedKmh / 3.6);
      if (v.look.two_wheeler) v.lateral = 0.5 * kLaneWidthM - kTwoWheelerKerbM;
      v.speed = v.desired_speed * rng->Uniform(kInitialMinFraction, 1.0);
      PlaceOnLane(&v);
      v.id = static_cast<int>(vehicles_.size()) + 1;
      vehicles_.push_back(v);
      if (scene_.overtaking_pairs) {
        // Partner on the outer lane, overtake_relative_kmh (+- 2) slower,
        // side by side.
        Vehicle w = v;
        w.look = RandomLook(rng, false, false);
        w.lane = roads_[lane.road].lanes[(lane.dir.x + lane.dir.y > 0 ? 0 : 2) + 1];
        w.s = s + rng->Uniform(-kPairOffsetM, kPairOffsetM);
        const double gap_kmh = scene_.overtake_relative_kmh;
        w.desired_speed =
            std::max(kMinPartnerSpeed,
                     v.desired_speed -
                         rng->Uniform(gap_kmh - kPairSpreadKmh, gap_kmh + kPairSpreadKmh) / 3.6);
        w.speed = std::min(v.speed, w.desired_speed);
        PlaceOnLane(&w);
        w.id = static_cast<int>(vehicles_.size()) + 1;
        vehicles_.push_back(w);
      }
    }
  }
}

void World::Step(double dt, double t) {
  for (auto& order : lane_order_) order.clear();
  for (int i = 0; i < static_cast<int>(vehicles_.size()); ++i) {
    const Vehicle& v = vehicles_[i];
    if (v.parked || v.look.two_wheeler) continue;
    if (!v.turning) {
      lane_order_[v.lane].emplace_back(v.s, i);
    } else {
      const double remaining = (0.5 * kPi - v.arc_theta) * v.arc_radius;
      lane_order_[v.target_lane].emplace_back(v.exit_s - remaining, i);
      lane_order_[v.lane].emplace_back(v.s + v.arc_theta * v.arc_radius, i);
    }
  }
  for (auto& order : lane_order_) std::sort(order.begin(), order.end());

  auto idm = [](double v, double v0, double gap, double dv) {
    const double free = 1 - std::pow(v / std::max(v0, kMinDesiredSpeed), 4);
    if (gap == INFINITY) return kMaxAccel * free;
    const double s_star =
        kMinGap + std::max(0.0, v * kTimeGap + v * dv / (2 * std::sqrt(kMaxAccel * kComfortDecel)));
    const double g = std::max(gap, kMinIdmGap);
    return kMaxAccel * (free - (s_star / g) * (s_star / g));
  };

  for (int i = 0; i < static_cast<int>(vehicles_.size()); ++i) {
    Vehicle& v = vehicles_[i];
    if (v.parked) continue;
    if (v.turning) {
      const double a = kMaxAccel * (1 - std::pow(v.speed / kTurnSpeed, 4));
      v.speed = std::max(0.0, v.speed + std::max(-kMaxTurnDecel, a) * dt);
      v.arc_theta += v.speed * dt / v.arc_radius;
      if (v.arc_theta >= 0.5 * kPi) {
        v.turning = false;
        v.s = v.exit_s + (v.arc_theta - 0.5 * kPi) * v.arc_radius;
        v.lane = v.target_lane;
        v.decided_crossing = -1;
        PlaceOnLane(&v);
      } else {
        const double th = v.arc_theta, r = v.arc_radius;
        v.pos = v.arc_center + (-v.arc_d2 * std::cos(th) + v.arc_d1 * std::sin(th)) * r;
        v.heading = v.arc_d1 * std::cos(th) + v.arc_d2 * std::sin(th);
      }
      continue;
    }
    const Lane& lane = lanes_[v.lane];
    // Next junction whose box the vehicle has not fully entered.
    int c = 0;
    while (c < static_cast<int>(lane.crossings.size()) &&
           lane.crossings[c] - kRoadHalfWidthM < v.s - 0.5 * v.look.length)
      ++c;
    double v0 = v.desired_speed;
    double accel = INFINITY;
    if (c < static_cast<int>(lane.crossings.size())) {
      const double sc = lane.crossings[c];
      if (c != v.decided_crossing) {
        v.decided_crossing = c;
        v.will_turn = !v.look.two_wheeler && decisions_.Chance(scene_.turn_probability);
      }
      const double s_p = sc + (lane.k == 1 ? -1.5 : 0.5) * kLaneWidthM;
      const double s_entry = s_p - (lane.k == 1 ? 1.5 : 2.5) * kLaneWidthM;
      if (v.will_turn && s_entry - v.s < kTurnSlowdownM) v0 = std::min(v0, kTurnSpeed);
      const double front = v.s + 0.5 * v.look.length;
      const double stop = sc - kStopLineM;
      if (!GreenFor(lane.crossing_junctions[c], roads_[lane.road].horizontal, t) &&
          front <= stop + kStopLineSlackM)
        accel = std::min(accel, idm(v.speed, v0, stop - front, v.speed));
      if (v.will_turn && v.s >= s_entry) {
        StartTurn(&v, c);
        continue;
      }
    }
    const auto& order = lane_order_[v.lane];
    auto it = std::upper_bound(order.begin(), order.end(), std::make_pair(v.s, i));
    while (it != order.end() && it->second == i) ++it;
    if (it != order.end()) {
      const Vehicle& lead = vehicles_[it->second];
      const double gap = it->first - v.s - 0.5 * (lead.look.length + v.look.length);
      accel = std::min(accel, idm(v.speed, v0, gap, v.speed - lead.speed));
    }
    if (accel == INFINITY) accel = idm(v.speed, v0, INFINITY, 0);
    accel = std::max(accel, -kMaxLaneDecel);
    v.speed = std::max(0.0, v.speed + accel * dt);
    v.s += v.speed * dt;
    if (v.s >= lane.length) {
      v.s -= lane.length;
      v.decided_crossing = -1;
    }
    PlaceOnLane(&v);
  }
}

}  // namespace aerostack::simulation
