// Internal to the simulation stage: geometry helpers, drawing and the
// street-layout constants shared by the files that build the World
// (world.cc, road_network.cc, ground_texture.cc, traffic.cc,
// vehicle_shapes.cc). World metres, x right, y down.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "aerostack/simulation/world.h"

namespace aerostack::simulation::world_internal {

constexpr double kPi = std::numbers::pi;
// Street cross-section, metres from the road centre line (lanes: world.h).
constexpr double kStopLineM = 13.0;  // stop line distance from the crossing centre line
constexpr double kZebraNearM = 8.5, kZebraFarM = 12.0;
constexpr double kParkingEdgeM = 9.5;  // outer edge of the parking strip
constexpr double kSidewalkEdgeM = 12.5;
inline const cv::Point2d kSunShadowPerM(0.45, 0.3);  // ground shadow offset per metre of height

inline cv::Point2d RightOf(cv::Point2d d) { return {-d.y, d.x}; }
inline double Dot(cv::Point2d a, cv::Point2d b) { return a.x * b.x + a.y * b.y; }

inline std::vector<cv::Point2d> RectCorners(cv::Point2d c, cv::Point2d along, double length,
                                            double width) {
  const cv::Point2d a = along * (0.5 * length), b = RightOf(along) * (0.5 * width);
  return {c + a - b, c + a + b, c - a + b, c - a - b};
}

inline std::vector<cv::Point2d> Circle(cv::Point2d c, double r, int n) {
  std::vector<cv::Point2d> out(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    out[i] = c + cv::Point2d(r * std::cos(a), r * std::sin(a));
  }
  return out;
}

inline uint8_t Grey(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

// Draws world-metre polygons into the ground texture (anti-aliased, 1/16 px).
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

}  // namespace aerostack::simulation::world_internal
