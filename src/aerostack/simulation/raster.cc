#include "aerostack/simulation/raster.h"

#include <climits>

namespace aerostack::simulation {

long long ConvexPixelCount(const std::vector<cv::Point2d>& pts) {
  double xmin = INFINITY, ymin = INFINITY;
  for (const auto& p : pts) {
    xmin = std::min(xmin, p.x);
    ymin = std::min(ymin, p.y);
  }
  if (!std::isfinite(xmin) || !std::isfinite(ymin)) return 0;
  // Shift by whole pixels so the grid is unbounded in effect.
  const double ox = std::floor(xmin), oy = std::floor(ymin);
  std::vector<cv::Point2d> shifted(pts);
  for (auto& p : shifted) p -= cv::Point2d(ox, oy);
  long long count = 0;
  RasterizeConvex(shifted, INT_MAX / 2, INT_MAX / 2,
                  [&](int, int c0, int c1) { count += c1 - c0; });
  return count;
}

std::vector<cv::Point2d> ConvexHull(std::vector<cv::Point2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const cv::Point2d& a, const cv::Point2d& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  if (pts.size() < 3) return pts;
  auto cross = [](const cv::Point2d& o, const cv::Point2d& a, const cv::Point2d& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<cv::Point2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace aerostack::simulation
