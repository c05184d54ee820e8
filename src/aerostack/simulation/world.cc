#include "aerostack/simulation/world.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace aerostack::simulation {
namespace {

constexpr double kPi = std::numbers::pi;
// IDM parameters (Treiber et al. 2000, city traffic).
constexpr double kMaxAccel = 1.5, kComfortDecel = 2.5, kMinGap = 2.0, kTimeGap = 1.2;
constexpr double kTurnSpeed = 20 / 3.6;
constexpr double kStopLineM = 13.0;  // stop line distance from the crossing centre line
constexpr double kZebraNearM = 8.5, kZebraFarM = 12.0;
constexpr double kParkingEdgeM = 9.5;  // outer edge of the parking strip
constexpr double kSidewalkEdgeM = 12.5;
const cv::Point2d kSunShadowPerM(0.45, 0.3);  // ground shadow offset per metre of height

cv::Point2d RightOf(cv::Point2d d) { return {-d.y, d.x}; }
double Dot(cv::Point2d a, cv::Point2d b) { return a.x * b.x + a.y * b.y; }

std::vector<cv::Point2d> RectCorners(cv::Point2d c, cv::Point2d along, double length,
                                     double width) {
  const cv::Point2d a = along * (0.5 * length), b = RightOf(along) * (0.5 * width);
  return {c + a - b, c + a + b, c - a + b, c - a - b};
}

std::vector<cv::Point2d> Circle(cv::Point2d c, double r, int n) {
  std::vector<cv::Point2d> out(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    out[i] = c + cv::Point2d(r * std::cos(a), r * std::sin(a));
  }
  return out;
}

// Local box of a vehicle: along in [a0, a1] x L, across in [b0, b1] x W.
std::vector<cv::Point2d> LocalQuad(const Vehicle& v, double a0, double a1, double b0, double b1) {
  const cv::Point2d d = v.heading, n = RightOf(v.heading);
  const double L = v.look.length, W = v.look.width;
  return {v.pos + d * (a1 * L) + n * (b0 * W), v.pos + d * (a1 * L) + n * (b1 * W),
          v.pos + d * (a0 * L) + n * (b1 * W), v.pos + d * (a0 * L) + n * (b0 * W)};
}

uint8_t Grey(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

}  // namespace

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0, v = 0, s = 0;
  do {
    u = Uniform(-1, 1);
    v = Uniform(-1, 1);
    s = u * u + v * v;
  } while (s >= 1 || s == 0);
  const double f = std::sqrt(-2 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

SceneParams ResolveScene(const SimulationOptions& options) {
  SceneParams p;
  switch (options.ParsedPreset()) {
    case SimulationPreset::kUrban:
      break;
    case SimulationPreset::kOcclusion:
      p.trees_per_100m = 5;
      p.tree_radius_min_m = 3.5;
      p.tree_radius_max_m = 6.5;
      p.tree_offset_m = 6.0;
      p.bridges = 4;
      p.power_lines = 4;
      break;
    case SimulationPreset::kParked:
      p.parked_per_100m = 11;
      p.parked_touching_fraction = 0.6;
      p.trees_per_100m = 0.5;
      break;
    case SimulationPreset::kTexture:
      p.cobblestone_roads = true;
      p.ground_noise = 10;
      p.trees_per_100m = 0.5;
      break;
    case SimulationPreset::kOvertake:
      p.overtaking_pairs = true;
      p.turn_probability = 0;
      p.two_wheeler_fraction = 0;
      p.traffic_per_km = 3.5;
      break;
    case SimulationPreset::kTurning:
      p.turn_probability = 0.8;
      break;
    case SimulationPreset::kDense:
      p.traffic_per_km = 10.5;
      p.parked_per_100m = 2;
      break;
    case SimulationPreset::kCalm:
      p.traffic_per_km = 1.0;
      p.two_wheeler_fraction = 0;
      p.parked_per_100m = 0;
      p.trees_per_100m = 0;
      p.power_lines = 0;
      p.bridges = 0;
      p.markings = false;
      p.textured_blocks = false;
      p.ground_noise = 3;
      p.turn_probability = 0.1;
      break;
  }
  if (options.traffic_per_km >= 0) p.traffic_per_km = options.traffic_per_km;
  if (options.turn_probability >= 0) p.turn_probability = options.turn_probability;
  if (options.two_wheeler_fraction >= 0) p.two_wheeler_fraction = options.two_wheeler_fraction;
  if (options.parked_per_100m >= 0) p.parked_per_100m = options.parked_per_100m;
  if (options.trees_per_100m >= 0) p.trees_per_100m = options.trees_per_100m;
  p.overtake_relative_kmh = options.overtake_relative_kmh;
  return p;
}

World::World(const SimulationOptions& options, const SceneParams& scene, double size_m,
             double px_per_m, Rng* rng)
    : options_(options),
      scene_(scene),
      size_m_(size_m),
      px_per_m_(px_per_m),
      decisions_(rng->Bits()) {
  const int n = static_cast<int>(std::ceil(size_m * px_per_m));
  texture_.create(n, n, CV_8UC1);
  asphalt_ = scene_.cobblestone_roads ? 110 : 95;
  BuildRoads(rng);
  PaintGround(rng);
  PlaceParked(rng);
  PlaceTraffic(rng);
  PlaceOccluders(rng);
  // Let queues and light phases settle for 30 s before the first frame, in
  // coarse 0.2 s steps (cheap; the IDM is stable at this step).
  const double dt = std::max(0.2, 1.0 / options.fps);
  const int warm_steps = static_cast<int>(30.0 / dt);
  for (int i = 0; i < warm_steps; ++i) Step(dt, (i + 1 - warm_steps) * dt);
}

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

// --- Ground texture -------------------------------------------------------

namespace {

struct Painter {
  cv::Mat* tex;
  double ppm;
  void Poly(const std::vector<cv::Point2d>& world, uint8_t grey) const {
    std::vector<cv::Point> px(world.size());
    for (size_t i = 0; i < world.size(); ++i)
      px[i] = cv::Point(static_cast<int>(std::lround(world[i].x * ppm * 16)),
                        static_cast<int>(std::lround(world[i].y * ppm * 16)));
    cv::fillConvexPoly(*tex, px.data(), static_cast<int>(px.size()), cv::Scalar(grey), cv::LINE_AA,
                       4);
  }
  void Rect(double x0, double y0, double x1, double y1, uint8_t grey) const {
    Poly({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, grey);
  }
  // Paving stones of `stone_px` pixels with darker joints.
  void Paving(double x0, double y0, double x1, double y1, int base, int stone_px, Rng* rng) const {
    const int c0 = std::max(0, static_cast<int>(x0 * ppm)),
              c1 = std::min(tex->cols, static_cast<int>(x1 * ppm));
    const int r0 = std::max(0, static_cast<int>(y0 * ppm)),
              r1 = std::min(tex->rows, static_cast<int>(y1 * ppm));
    const uint64_t salt = rng->Bits();
    for (int r = r0; r < r1; ++r) {
      uint8_t* row = tex->ptr<uint8_t>(r);
      const int course = r / stone_px;
      const int shift = (course & 1) * (stone_px / 2);
      for (int c = c0; c < c1; ++c) {
        const int cc = c + shift;
        if (r % stone_px == 0 || cc % stone_px == 0) {
          row[c] = Grey(base - 28);
          continue;
        }
        uint64_t h = (static_cast<uint64_t>(course) * 0x9E3779B97F4A7C15ULL) ^
                     (static_cast<uint64_t>(cc / stone_px) * 0xC2B2AE3D27D4EB4FULL) ^ salt;
        h ^= h >> 29;
        h *= 0xBF58476D1CE4E5B9ULL;
        h ^= h >> 32;
        row[c] = Grey(base + static_cast<int>(h % 31) - 15);
      }
    }
  }
};

}  // namespace

void World::PaintGround(Rng* rng) {
  texture_.setTo(cv::Scalar(scene_.textured_blocks ? 100 : 110));
  // Blocks between roads (and the world border).
  std::vector<double> xs{-kSidewalkEdgeM}, ys{-kSidewalkEdgeM};
  for (const Road& r : roads_) (r.horizontal ? ys : xs).push_back(r.position);
  xs.push_back(size_m_ + kSidewalkEdgeM);
  ys.push_back(size_m_ + kSidewalkEdgeM);
  if (scene_.textured_blocks) {
    for (size_t i = 0; i + 1 < xs.size(); ++i)
      for (size_t j = 0; j + 1 < ys.size(); ++j)
        PaintBlock(cv::Rect2d(xs[i] + kSidewalkEdgeM, ys[j] + kSidewalkEdgeM,
                              xs[i + 1] - xs[i] - 2 * kSidewalkEdgeM,
                              ys[j + 1] - ys[j] - 2 * kSidewalkEdgeM),
                   rng);
  } else {
    PaintMeadow(rng);
  }
  PaintRoads(rng);

  // Low-frequency brightness variation and fine grain over everything.
  const int n = texture_.rows;
  const int coarse_n = std::max(2, n / 48);
  cv::Mat coarse(coarse_n, coarse_n, CV_8UC1), smooth;  // 128 + 7 x N(0, 1)
  for (int r = 0; r < coarse_n; ++r)
    for (int c = 0; c < coarse_n; ++c) coarse.at<uint8_t>(r, c) = Grey(128 + 7.0 * rng->Normal());
  cv::resize(coarse, smooth, texture_.size(), 0, 0, cv::INTER_CUBIC);
  uint64_t state = rng->Bits() | 1;
  const double grain = scene_.ground_noise;
  for (int r = 0; r < n; ++r) {
    uint8_t* row = texture_.ptr<uint8_t>(r);
    const uint8_t* low = smooth.ptr<uint8_t>(r);
    for (int c = 0; c < n; ++c) {
      state ^= state << 13;
      state ^= state >> 7;
      state ^= state << 17;
      const double u = static_cast<double>(state >> 40) * 0x1.0p-24 - 0.5;  // [-0.5, 0.5)
      row[c] = Grey(row[c] + (low[c] - 128) + 2.0 * grain * u);
    }
  }
}

void World::PaintMeadow(Rng* rng) {
  const int n = texture_.rows;
  // Two octaves of smooth noise: tufts (~1 m) and patches (~4 m).
  cv::Mat meadow(n, n, CV_32FC1, cv::Scalar(0));
  const double octaves[2][2] = {{1.0, 0.8}, {4.0, 0.6}};  // cell m, weight
  for (const auto& [cell_m, weight] : octaves) {
    const int cells = std::max(2, static_cast<int>(std::ceil(size_m_ / cell_m)));
    cv::Mat coarse(cells, cells, CV_32FC1), fine;
    for (int r = 0; r < cells; ++r)
      for (int c = 0; c < cells; ++c)
        coarse.at<float>(r, c) = static_cast<float>(weight * rng->Normal());
    cv::resize(coarse, fine, texture_.size(), 0, 0, cv::INTER_CUBIC);
    meadow += fine;
  }
  const double contrast = scene_.meadow_contrast;
  for (int r = 0; r < n; ++r) {
    uint8_t* row = texture_.ptr<uint8_t>(r);
    const float* m = meadow.ptr<float>(r);
    for (int c = 0; c < n; ++c) row[c] = Grey(row[c] + contrast * m[c]);
  }
  // Shrubs: dark round blobs with a lighter rim, strong isolated corners.
  const int shrubs = static_cast<int>(scene_.shrubs_per_100m2 * size_m_ * size_m_ / 100.0);
  for (int i = 0; i < shrubs; ++i) {
    const cv::Point2d centre(rng->Uniform(0, size_m_), rng->Uniform(0, size_m_));
    const double radius_px = rng->Uniform(0.4, 1.2) * px_per_m_;
    const cv::Point centre_px(static_cast<int>(centre.x * px_per_m_),
                              static_cast<int>(centre.y * px_per_m_));
    const double shade = rng->Uniform(-45, -20);
    cv::circle(texture_, centre_px, static_cast<int>(radius_px + 1.5),
               cv::Scalar(Grey(110 - 0.3 * shade)), cv::FILLED, cv::LINE_AA);
    cv::circle(texture_, centre_px, std::max(1, static_cast<int>(radius_px)),
               cv::Scalar(Grey(110 + shade)), cv::FILLED, cv::LINE_AA);
  }
}

void World::PaintBlock(const cv::Rect2d& block, Rng* rng) {
  if (block.width < 10 || block.height < 10) return;
  Painter paint{&texture_, px_per_m_};
  const double x0 = block.x, y0 = block.y, x1 = block.x + block.width;
  double y1 = block.y + block.height;
  const double kind = rng->Uniform();
  if (kind < 0.5) {  // buildings
    paint.Rect(x0, y0, x1, y1, 125);
    const int cols = 2 + rng->Int(2), rows = 2 + rng->Int(2);
    const double cw = block.width / cols, rh = block.height / rows;
    for (int i = 0; i < cols; ++i) {
      for (int j = 0; j < rows; ++j) {
        const double m1 = rng->Uniform(2, 6), m2 = rng->Uniform(2, 6);
        const double bx0 = x0 + i * cw + m1, by0 = y0 + j * rh + m2;
        const double bx1 = x0 + (i + 1) * cw - rng->Uniform(2, 6),
                     by1 = y0 + (j + 1) * rh - rng->Uniform(2, 6);
        if (bx1 - bx0 < 6 || by1 - by0 < 6) continue;
        const double height = rng->Uniform(6, 20);
        const cv::Point2d sh = kSunShadowPerM * height;
        paint.Rect(bx0 + sh.x, by0 + sh.y, bx1 + sh.x, by1 + sh.y, 45);
        const double style = rng->Uniform();
        double g = rng->Uniform(70, 200);
        if (style < 0.1) g = 238;
        if (style > 0.92) g = 28;
        paint.Rect(bx0 - 0.3, by0 - 0.3, bx1 + 0.3, by1 + 0.3, Grey(g < 60 ? 90 : 40));
        if (rng->Chance(0.55)) {  // gable roof, ridge along the long side
          if (bx1 - bx0 > by1 - by0) {
            const double ym = 0.5 * (by0 + by1);
            paint.Rect(bx0, by0, bx1, ym, Grey(g));
            paint.Rect(bx0, ym, bx1, by1, Grey(g * 0.78));
            paint.Rect(bx0, ym - 0.2, bx1, ym + 0.2, Grey(g + 25));
          } else {
            const double xm = 0.5 * (bx0 + bx1);
            paint.Rect(bx0, by0, xm, by1, Grey(g));
            paint.Rect(xm, by0, bx1, by1, Grey(g * 0.78));
            paint.Rect(xm - 0.2, by0, xm + 0.2, by1, Grey(g + 25));
          }
        } else {  // flat roof with a few rooftop units
          paint.Rect(bx0, by0, bx1, by1, Grey(g));
          const int units = rng->Int(4);
          for (int u = 0; u < units; ++u) {
            const double ux = rng->Uniform(bx0 + 1, bx1 - 3), uy = rng->Uniform(by0 + 1, by1 - 3);
            const double us = rng->Uniform(1.2, 2.5);
            paint.Rect(ux + 0.6, uy + 0.4, ux + us + 0.6, uy + us + 0.4, Grey(g * 0.5));
            paint.Rect(ux, uy, ux + us, uy + us, Grey(std::min(250.0, g + 40)));
          }
        }
      }
    }
  } else if (kind < 0.65) {  // parking lot on part of the block, the rest grass
    paint.Rect(x0, y0, x1, y1, 92);
    y1 = y0 + std::min(block.height, 31.0);
    paint.Rect(x0, y0, x1, y1, 82);
    for (double ry = y0 + 1; ry + 5 < y1; ry += 12.5) {
      for (double sx = x0 + 1; sx + 2.5 < x1; sx += 2.6) paint.Rect(sx, ry, sx + 0.15, ry + 5, 185);
      paint.Rect(x0 + 1, ry + 5, x1 - 1, ry + 5.15, 185);
    }
  } else if (kind < 0.8) {  // paved plaza
    paint.Paving(x0, y0, x1, y1, 135, 3, rng);
  } else {  // park: darker grass, paths, trees painted flat (nothing drives there)
    paint.Rect(x0, y0, x1, y1, 88);
    paint.Rect(x0, 0.5 * (y0 + y1) - 1.5, x1, 0.5 * (y0 + y1) + 1.5, 150);
    paint.Rect(0.5 * (x0 + x1) - 1.5, y0, 0.5 * (x0 + x1) + 1.5, y1, 150);
    const int trees = 6 + rng->Int(10);
    for (int t = 0; t < trees; ++t) {
      const cv::Point2d c(rng->Uniform(x0 + 4, x1 - 4), rng->Uniform(y0 + 4, y1 - 4));
      const double r = rng->Uniform(2, 5);
      paint.Poly(Circle(c + kSunShadowPerM * 8.0, r, 16), 50);
      paint.Poly(Circle(c, r, 16), Grey(rng->Uniform(45, 75)));
    }
  }
  if (kind >= 0.5 && kind < 0.65) {
    // Remember the lot for parked cars: encoded as a pseudo-road-free area.
    for (double ry = y0 + 1; ry + 5 < y1; ry += 12.5) {
      for (double sx = x0 + 1; sx + 2.5 < x1; sx += 2.6) {
        if (!rng->Chance(0.5)) continue;
        Vehicle v;
        v.parked = true;
        v.look = RandomLook(rng, false, false);
        v.look.length = std::min(v.look.length, 4.8);
        v.look.width = std::min(v.look.width, 2.0);
        v.heading = rng->Chance(0.5) ? cv::Point2d(0, 1) : cv::Point2d(0, -1);
        v.pos =
            cv::Point2d(sx + 1.3 + rng->Uniform(-0.15, 0.15), ry + 2.5 + rng->Uniform(-0.2, 0.2));
        v.id = static_cast<int>(vehicles_.size()) + 1;
        vehicles_.push_back(v);
      }
    }
  }
}

void World::PaintRoads(Rng* rng) {
  Painter paint{&texture_, px_per_m_};
  const double S = size_m_;
  auto band = [&](const Road& r, double a, double b, uint8_t grey) {  // offsets a < b
    if (r.horizontal)
      paint.Rect(0, r.position + a, S, r.position + b, grey);
    else
      paint.Rect(r.position + a, 0, r.position + b, S, grey);
  };
  for (const Road& r : roads_) {
    if (scene_.textured_blocks) {
      band(r, -kSidewalkEdgeM, kSidewalkEdgeM, 150);
      band(r, -kSidewalkEdgeM, -kSidewalkEdgeM + 0.3, 110);
      band(r, kSidewalkEdgeM - 0.3, kSidewalkEdgeM, 110);
    }
    band(r, -kParkingEdgeM, kParkingEdgeM, Grey(asphalt_ - 8));
    band(r, -kParkingEdgeM, -kParkingEdgeM + 0.25, 170);  // kerb
    band(r, kParkingEdgeM - 0.25, kParkingEdgeM, 170);
  }
  for (const Road& r : roads_) band(r, -kRoadHalfWidthM, kRoadHalfWidthM, asphalt_);
  if (scene_.cobblestone_roads) {
    for (const Road& r : roads_) {
      if (r.horizontal)
        paint.Paving(0, r.position - kRoadHalfWidthM, S, r.position + kRoadHalfWidthM, asphalt_, 3,
                     rng);
      else
        paint.Paving(r.position - kRoadHalfWidthM, 0, r.position + kRoadHalfWidthM, S, asphalt_, 3,
                     rng);
    }
  }
  if (!scene_.markings) return;
  const uint8_t white = 215;
  for (const Road& r : roads_) {
    std::vector<double> cross;
    for (const Road& c : roads_)
      if (c.horizontal != r.horizontal) cross.push_back(c.position);
    // Segment [p0, p1] along the road at lateral offsets [a, b].
    auto mark = [&](double p0, double p1, double a, double b, uint8_t grey) {
      if (r.horizontal)
        paint.Rect(p0, r.position + a, p1, r.position + b, grey);
      else
        paint.Rect(r.position + a, p0, r.position + b, p1, grey);
    };
    // Stretches between junctions (markings stop kStopLineM before each).
    std::vector<double> bounds{-kStopLineM};
    for (double c : cross) bounds.push_back(c);
    bounds.push_back(S + kStopLineM);
    std::sort(bounds.begin(), bounds.end());
    for (size_t i = 0; i + 1 < bounds.size(); ++i) {
      const double p0 = std::max(0.0, bounds[i] + kStopLineM);
      const double p1 = std::min(S, bounds[i + 1] - kStopLineM);
      if (p1 <= p0) continue;
      mark(p0, p1, -0.3, -0.15, white);  // double centre line
      mark(p0, p1, 0.15, 0.3, white);
      mark(p0, p1, -kRoadHalfWidthM, -kRoadHalfWidthM + 0.15, white);  // edge lines
      mark(p0, p1, kRoadHalfWidthM - 0.15, kRoadHalfWidthM, white);
      for (double p = p0; p < p1; p += 9.0) {  // lane dividers, 3 m dash / 6 m gap
        const double q = std::min(p1, p + 3.0);
        mark(p, q, -kLaneWidthM - 0.07, -kLaneWidthM + 0.08, white);
        mark(p, q, kLaneWidthM - 0.07, kLaneWidthM + 0.08, white);
      }
    }
    for (double c : cross) {
      for (double sgn : {-1.0, 1.0}) {
        // Zebra crossing: 0.5 m stripes across the road.
        for (double t = -kRoadHalfWidthM + 0.3; t + 0.5 < kRoadHalfWidthM; t += 1.0) {
          const double p0 = c + sgn * kZebraNearM, p1 = c + sgn * kZebraFarM;
          mark(std::min(p0, p1), std::max(p0, p1), t, t + 0.5, white);
        }
        // Stop line across the lanes that approach this junction from this side
        // (right-hand traffic: +axis lanes are on the positive-offset side).
        const double p = c + sgn * kStopLineM;
        const double a = sgn < 0 ? 0.3 : -kRoadHalfWidthM, b = sgn < 0 ? kRoadHalfWidthM : -0.3;
        mark(p - 0.2, p + 0.2, a, b, white);
        if (scene_.cobblestone_roads) {  // direction arrows on the texture preset
          for (double lane_c : {0.5, 1.5}) {
            const double off = (sgn < 0 ? 1 : -1) * lane_c * kLaneWidthM;
            const double p2 = c + sgn * (kStopLineM + 6);
            mark(std::min(p2, p2 + sgn * 4), std::max(p2, p2 + sgn * 4), off - 0.1, off + 0.1,
                 white);
            mark(p2 + sgn * 0.5 - 0.4, p2 + sgn * 0.5 + 0.4, off - 0.6, off + 0.6, white);
          }
        }
      }
    }
  }
}

VehicleLook World::RandomLook(Rng* rng, bool allow_two_wheeler, bool allow_large) {
  VehicleLook look;
  if (allow_two_wheeler && rng->Chance(scene_.two_wheeler_fraction)) {
    look.two_wheeler = true;
    const bool moto = rng->Chance(0.5);
    look.object_class = moto ? ObjectClass::kMotorcycle : ObjectClass::kBicycle;
    look.length = moto ? 2.1 : 1.8;
    look.width = moto ? 0.8 : 0.6;
    look.body = Grey(rng->Uniform(20, 230));
    look.roof = Grey(rng->Chance(0.5) ? 35 : 200);  // rider
    look.glass = look.roof;
    return look;
  }
  const double u = rng->Uniform();
  if (u < 0.75 || !allow_large) {
    look.object_class = ObjectClass::kCar;
    look.length = rng->Uniform(4.2, 4.9);
    look.width = rng->Uniform(1.7, 1.9);
  } else if (u < 0.87) {
    look.object_class = ObjectClass::kVan;
    look.length = rng->Uniform(5.0, 6.0);
    look.width = rng->Uniform(1.9, 2.1);
  } else if (u < 0.94) {
    look.object_class = ObjectClass::kTruck;
    look.length = rng->Uniform(8.0, 12.0);
    look.width = 2.5;
  } else {
    look.object_class = ObjectClass::kBus;
    look.length = rng->Uniform(10.0, 12.0);
    look.width = 2.55;
  }
  const double tone = rng->Uniform();
  if (tone < 0.35) {  // bright
    look.body = Grey(rng->Uniform(175, 245));
    look.glass = Grey(rng->Uniform(25, 55));
  } else if (tone < 0.7) {  // dark
    look.body = Grey(rng->Uniform(15, 60));
    look.glass = Grey(rng->Uniform(60, 90));
  } else {  // road-coloured, low contrast
    look.body = Grey(asphalt_ + rng->Uniform(-12, 12));
    look.glass = Grey(rng->Uniform(35, 60));
  }
  look.roof = Grey(look.body + rng->Uniform(-15, 15));
  if (look.object_class == ObjectClass::kTruck) look.roof = Grey(rng->Uniform(140, 240));
  return look;
}

void World::PlaceParked(Rng* rng) {
  const double slot = 6.5;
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
        double offset = kRoadHalfWidthM + 0.2 + 0.5 * v.look.width + rng->Uniform(0, 0.4);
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

void World::PlaceOnLane(Vehicle* v) const {
  const Lane& lane = lanes_[v->lane];
  v->heading = lane.dir;
  v->pos = lane.origin + lane.dir * v->s + RightOf(lane.dir) * v->lateral;
}

void World::PlaceTraffic(Rng* rng) {
  const double limit = std::min(60.0, options_.speed_limit_kmh) / 3.6;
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
      if (s - last < 14) continue;
      last = s;
      Vehicle v;
      v.look = RandomLook(rng, true, true);
      v.lane = l;
      v.s = s;
      v.desired_speed = v.look.object_class == ObjectClass::kBicycle
                            ? rng->Uniform(12, 20) / 3.6
                            : limit * rng->Uniform(0.6, 1.1);
      v.desired_speed = std::min(v.desired_speed, 60 / 3.6);
      if (v.look.two_wheeler) v.lateral = 0.5 * kLaneWidthM - 0.7;
      v.speed = v.desired_speed * rng->Uniform(0.3, 1.0);
      PlaceOnLane(&v);
      v.id = static_cast<int>(vehicles_.size()) + 1;
      vehicles_.push_back(v);
      if (scene_.overtaking_pairs) {
        // Partner on the outer lane, overtake_relative_kmh (+- 2) slower,
        // side by side.
        Vehicle w = v;
        w.look = RandomLook(rng, false, false);
        w.lane = roads_[lane.road].lanes[(lane.dir.x + lane.dir.y > 0 ? 0 : 2) + 1];
        w.s = s + rng->Uniform(-3, 3);
        const double gap_kmh = scene_.overtake_relative_kmh;
        w.desired_speed =
            std::max(3.0, v.desired_speed - rng->Uniform(gap_kmh - 2, gap_kmh + 2) / 3.6);
        w.speed = std::min(v.speed, w.desired_speed);
        PlaceOnLane(&w);
        w.id = static_cast<int>(vehicles_.size()) + 1;
        vehicles_.push_back(w);
      }
    }
  }
}

void World::PlaceOccluders(Rng* rng) {
  Painter paint{&texture_, px_per_m_};
  const double p_tree = std::min(1.0, scene_.trees_per_100m * 8.0 / 100.0);
  for (const Road& r : roads_) {
    std::vector<double> cross;
    for (const Road& c : roads_)
      if (c.horizontal != r.horizontal) cross.push_back(c.position);
    for (double side : {-1.0, 1.0}) {
      for (double p = 4; p < size_m_ - 4; p += 8.0) {
        bool near = false;
        for (double c : cross) near = near || std::abs(p - c) < kSidewalkEdgeM + 2;
        if (near || !rng->Chance(p_tree)) continue;
        const double radius = rng->Uniform(scene_.tree_radius_min_m, scene_.tree_radius_max_m);
        const double off = side * (scene_.tree_offset_m + rng->Uniform(-2, 2));
        const cv::Point2d c =
            r.horizontal ? cv::Point2d(p, r.position + off) : cv::Point2d(r.position + off, p);
        paint.Poly(Circle(c + kSunShadowPerM * rng->Uniform(6, 10), radius, 16), 55);
        Occluder o;
        o.outline = Circle(c, radius, 16);
        o.grey = Grey(rng->Uniform(40, 75));
        const int blobs = 3 + rng->Int(3);
        for (int b = 0; b < blobs; ++b) {
          const double br = radius * rng->Uniform(0.25, 0.45);
          const double a = rng->Uniform(0, 2 * kPi), d = rng->Uniform(0, radius * 0.92 - br);
          o.details.push_back({Circle(c + cv::Point2d(d * std::cos(a), d * std::sin(a)), br, 10),
                               Grey(o.grey + rng->Uniform(-18, 25))});
        }
        o.bounds = cv::Rect2d(c.x - radius, c.y - radius, 2 * radius, 2 * radius);
        occluders_.push_back(std::move(o));
      }
    }
  }
  for (int i = 0; i < scene_.bridges && !roads_.empty(); ++i) {
    const Road& r = roads_[rng->Int(static_cast<int>(roads_.size()))];
    const double p = rng->Uniform(0.2, 0.8) * size_m_;
    const double half_len = 25, half_w = rng->Uniform(4, 7);
    const cv::Point2d c = r.horizontal ? cv::Point2d(p, r.position) : cv::Point2d(r.position, p);
    const cv::Point2d across = r.horizontal ? cv::Point2d(0, 1) : cv::Point2d(1, 0);
    Occluder o;
    o.outline = RectCorners(c, across, 2 * half_len, 2 * half_w);
    o.grey = Grey(rng->Uniform(120, 170));
    const cv::Point2d n = RightOf(across);
    o.details.push_back({RectCorners(c + n * (half_w - 0.4), across, 2 * half_len, 0.6), 50});
    o.details.push_back({RectCorners(c - n * (half_w - 0.4), across, 2 * half_len, 0.6), 50});
    o.details.push_back({RectCorners(c, across, 2 * half_len, 0.2), 210});
    std::vector<cv::Point2d> shadow = o.outline;
    for (auto& q : shadow) q += kSunShadowPerM * 6.0;
    paint.Poly(shadow, 50);
    o.bounds = cv::Rect2d(c.x - half_len, c.y - half_len, 2 * half_len, 2 * half_len);
    occluders_.push_back(std::move(o));
  }
  for (int i = 0; i < scene_.power_lines; ++i) {
    const cv::Point2d a(rng->Uniform(0, size_m_), 0), b(rng->Uniform(0, size_m_), size_m_);
    cv::Point2d d = b - a;
    const double len = std::hypot(d.x, d.y);
    d *= 1.0 / len;
    for (int cable = 0; cable < 3; ++cable) {
      Occluder o;
      const cv::Point2d c = 0.5 * (a + b) + RightOf(d) * (1.5 * cable);
      o.outline = RectCorners(c, d, len, 0.35);
      o.grey = 35;
      o.bounds = cv::Rect2d(0, 0, size_m_, size_m_);
      occluders_.push_back(std::move(o));
    }
  }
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
    const double free = 1 - std::pow(v / std::max(v0, 0.1), 4);
    if (gap == INFINITY) return kMaxAccel * free;
    const double s_star =
        kMinGap + std::max(0.0, v * kTimeGap + v * dv / (2 * std::sqrt(kMaxAccel * kComfortDecel)));
    const double g = std::max(gap, 0.1);
    return kMaxAccel * (free - (s_star / g) * (s_star / g));
  };

  for (int i = 0; i < static_cast<int>(vehicles_.size()); ++i) {
    Vehicle& v = vehicles_[i];
    if (v.parked) continue;
    if (v.turning) {
      const double a = kMaxAccel * (1 - std::pow(v.speed / kTurnSpeed, 4));
      v.speed = std::max(0.0, v.speed + std::max(-3.0, a) * dt);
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
      if (v.will_turn && s_entry - v.s < 40) v0 = std::min(v0, kTurnSpeed);
      const double front = v.s + 0.5 * v.look.length;
      const double stop = sc - kStopLineM;
      if (!GreenFor(lane.crossing_junctions[c], roads_[lane.road].horizontal, t) &&
          front <= stop + 0.5)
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
    accel = std::max(accel, -9.0);
    v.speed = std::max(0.0, v.speed + accel * dt);
    v.s += v.speed * dt;
    if (v.s >= lane.length) {
      v.s -= lane.length;
      v.decided_crossing = -1;
    }
    PlaceOnLane(&v);
  }
}

void World::BodyOutline(const Vehicle& v, std::vector<cv::Point2d>* outline) {
  const cv::Point2d d = v.heading, n = RightOf(v.heading);
  const double a = 0.5 * v.look.length, b = 0.5 * v.look.width;
  outline->clear();
  if (v.look.object_class == ObjectClass::kCar || v.look.object_class == ObjectClass::kVan) {
    const double ch = std::min(0.35, 0.3 * b);  // chamfered corners
    for (const cv::Point2d& q :
         {cv::Point2d(a, -b + ch), cv::Point2d(a, b - ch), cv::Point2d(a - ch, b),
          cv::Point2d(-a + ch, b), cv::Point2d(-a, b - ch), cv::Point2d(-a, -b + ch),
          cv::Point2d(-a + ch, -b), cv::Point2d(a - ch, -b)})
      outline->push_back(v.pos + d * q.x + n * q.y);
  } else {
    for (const cv::Point2d& q :
         {cv::Point2d(a, -b), cv::Point2d(a, b), cv::Point2d(-a, b), cv::Point2d(-a, -b)})
      outline->push_back(v.pos + d * q.x + n * q.y);
  }
}

void World::BodyDetails(const Vehicle& v, std::vector<Occluder::Detail>* details) {
  details->clear();
  const VehicleLook& k = v.look;
  auto add = [&](double a0, double a1, double b0, double b1, uint8_t grey) {
    details->push_back({LocalQuad(v, a0, a1, b0, b1), grey});
  };
  switch (k.object_class) {
    case ObjectClass::kCar:
      add(-0.26, 0.12, -0.42, 0.42, k.roof);
      add(0.12, 0.30, -0.40, 0.40, k.glass);
      add(-0.40, -0.26, -0.38, 0.38, k.glass);
      break;
    case ObjectClass::kVan:
      add(-0.48, 0.30, -0.45, 0.45, k.roof);
      add(0.30, 0.42, -0.42, 0.42, k.glass);
      break;
    case ObjectClass::kTruck:
      add(0.27, 0.30, -0.5, 0.5, 30);
      add(-0.49, 0.27, -0.48, 0.48, k.roof);
      add(0.43, 0.48, -0.42, 0.42, k.glass);
      break;
    case ObjectClass::kBus:
      add(-0.48, 0.48, -0.36, 0.36, k.roof);
      add(-0.45, 0.42, 0.38, 0.48, k.glass);
      add(-0.45, 0.42, -0.48, -0.38, k.glass);
      add(-0.12, 0.05, -0.22, 0.22, Grey(k.roof + 35));
      break;
    default:  // two-wheelers: the rider
      add(-0.22, 0.12, -0.45, 0.45, k.roof);
      break;
  }
}

double World::BodyHeight(const Vehicle& v) {
  switch (v.look.object_class) {
    case ObjectClass::kTruck:
    case ObjectClass::kBus:
      return 3.3;
    case ObjectClass::kVan:
      return 2.2;
    case ObjectClass::kCar:
      return 1.5;
    default:
      return 1.3;
  }
}

cv::Point2d World::SunShadowPerM() { return kSunShadowPerM; }

}  // namespace aerostack::simulation
