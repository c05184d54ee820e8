#include "aerostack/simulation/world_internal.h"

namespace aerostack::simulation {

using namespace world_internal;  // NOLINT(google-build-using-namespace)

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

}  // namespace aerostack::simulation
