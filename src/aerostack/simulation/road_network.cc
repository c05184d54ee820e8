// Road grid, lanes, junctions and their traffic lights; turn geometry.
#include "aerostack/simulation/world_internal.h"

namespace aerostack::simulation {

using namespace world_internal;  // NOLINT(google-build-using-namespace)

void World::BuildRoads(Rng* rng) {
  const double block = options_.block_size_m;
  std::vector<double> xs, ys;
  for (double x = rng->Uniform(0.3, 0.7) * block; x < size_m_ - 30; x += block)
    if (x > 30) xs.push_back(x);
  for (double y = rng->Uniform(0.3, 0.7) * block; y < size_m_ - 30; y += block)
    if (y > 30) ys.push_back(y);
  for (double y : ys) roads_.push_back({true, y, {}});
  for (double x : xs) roads_.push_back({false, x, {}});
  const int nh = static_cast<int>(ys.size()), nv = static_cast<int>(xs.size());
  junctions_.resize(static_cast<size_t>(nh) * nv);
  for (auto& j : junctions_) j.phase_s = rng->Uniform(0, options_.light_cycle_s);
  for (int r = 0; r < static_cast<int>(roads_.size()); ++r) {
    Road& road = roads_[r];
    for (int dir = 0; dir < 2; ++dir) {
      const double sign = dir == 0 ? 1 : -1;
      const cv::Point2d d = road.horizontal ? cv::Point2d(sign, 0) : cv::Point2d(0, sign);
      const cv::Point2d start = road.horizontal
                                    ? cv::Point2d(dir == 0 ? 0 : size_m_, road.position)
                                    : cv::Point2d(road.position, dir == 0 ? 0 : size_m_);
      for (int k = 0; k < 2; ++k) {
        Lane lane;
        lane.dir = d;
        lane.origin = start + RightOf(d) * ((k + 0.5) * kLaneWidthM);
        lane.length = size_m_;
        lane.road = r;
        lane.k = k;
        std::vector<std::pair<double, int>> cross;
        for (int c = 0; c < static_cast<int>(roads_.size()); ++c) {
          if (roads_[c].horizontal == road.horizontal) continue;
          const cv::Point2d on_c = road.horizontal ? cv::Point2d(roads_[c].position, 0)
                                                   : cv::Point2d(0, roads_[c].position);
          const double s =
              road.horizontal ? (on_c.x - lane.origin.x) * d.x : (on_c.y - lane.origin.y) * d.y;
          cross.emplace_back(s, c);
        }
        std::sort(cross.begin(), cross.end());
        for (const auto& [s, c] : cross) {
          lane.crossings.push_back(s);
          lane.crossing_roads.push_back(c);
          const int hi = road.horizontal ? r : c;
          const int vi = (road.horizontal ? c : r) - nh;
          lane.crossing_junctions.push_back(hi * nv + vi);
        }
        road.lanes[dir * 2 + k] = static_cast<int>(lanes_.size());
        lanes_.push_back(std::move(lane));
      }
    }
  }
  lane_order_.resize(lanes_.size());
}

void World::PlaceOnLane(Vehicle* v) const {
  const Lane& lane = lanes_[v->lane];
  v->heading = lane.dir;
  v->pos = lane.origin + lane.dir * v->s + RightOf(lane.dir) * v->lateral;
}

bool World::GreenFor(int junction, bool horizontal, double t) const {
  const double cycle = options_.light_cycle_s;
  double phase = std::fmod(t + junctions_[junction].phase_s, cycle);
  if (phase < 0) phase += cycle;
  const double half = 0.5 * cycle;
  return horizontal ? phase < half - 3 : (phase >= half && phase < cycle - 3);
}

void World::StartTurn(Vehicle* v, int crossing) {
  const Lane& l1 = lanes_[v->lane];
  const Road& b = roads_[l1.crossing_roads[crossing]];
  const cv::Point2d d1 = l1.dir;
  const bool right = l1.k == 1;
  const cv::Point2d d2 = right ? RightOf(d1) : -RightOf(d1);
  const cv::Point2d b_dir0 = b.horizontal ? cv::Point2d(1, 0) : cv::Point2d(0, 1);
  const int target = b.lanes[(Dot(d2, b_dir0) > 0 ? 0 : 2) + l1.k];
  const Lane& l2 = lanes_[target];
  const double s_p = Dot(l2.origin - l1.origin, d1);
  const double u_p = Dot(l1.origin - l2.origin, d2);
  const cv::Point2d p = l1.origin + d1 * s_p;
  const double r = right ? 1.5 * kLaneWidthM : 2.5 * kLaneWidthM;
  v->turning = true;
  v->target_lane = target;
  v->arc_radius = r;
  v->arc_d1 = d1;
  v->arc_d2 = d2;
  v->arc_center = p - d1 * r + d2 * r;
  v->arc_theta = std::max(0.0, (v->s - (s_p - r)) / r);
  v->exit_s = u_p + r;
}

}  // namespace aerostack::simulation
