// Scanline rasterisation of convex polygons for the simulator. One routine
// decides pixel ownership for both the rendered image and the label mask, so
// the ground truth is exact by construction.
//
// Pixel (c, r) belongs to a polygon iff its centre (c, r) lies inside it
// (OpenCV's warpPerspective convention); a centre on a left or top edge is
// inside, one on a right or bottom edge is outside, so polygons that share an
// edge never both own a pixel.
#pragma once

#include <algorithm>
#include <cmath>
#include <opencv2/core/types.hpp>
#include <vector>

namespace aerostack::simulation {

// Calls span(row, col_begin, col_end) for each row of pixels inside the convex
// polygon `pts` (any winding), clipped to [0, width) x [0, height); the span
// holds the columns col_begin <= c < col_end (never empty).
template <typename SpanFn>
void RasterizeConvex(const cv::Point2d* pts, int n, int width, int height, SpanFn&& span) {
  if (n < 3) return;
  double ymin = pts[0].y, ymax = pts[0].y;
  for (int i = 1; i < n; ++i) {
    ymin = std::min(ymin, pts[i].y);
    ymax = std::max(ymax, pts[i].y);
  }
  if (!(ymin < ymax)) return;  // also rejects NaN
  const int r0 = std::max(0, static_cast<int>(std::ceil(ymin)));
  const int r1 = std::min(height - 1, static_cast<int>(std::ceil(ymax)) - 1);
  for (int r = r0; r <= r1; ++r) {
    double xl = INFINITY, xr = -INFINITY;
    for (int i = 0; i < n; ++i) {
      const cv::Point2d& a = pts[i];
      const cv::Point2d& b = pts[(i + 1) % n];
      if ((a.y <= r && r < b.y) || (b.y <= r && r < a.y)) {
        const double x = a.x + (r - a.y) * (b.x - a.x) / (b.y - a.y);
        xl = std::min(xl, x);
        xr = std::max(xr, x);
      }
    }
    if (!(xl < xr)) continue;
    const int c0 = std::max(0, static_cast<int>(std::ceil(xl)));
    const int c1 = std::min(width, static_cast<int>(std::ceil(xr)));
    if (c0 < c1) span(r, c0, c1);
  }
}

template <typename SpanFn>
void RasterizeConvex(const std::vector<cv::Point2d>& pts, int width, int height, SpanFn&& span) {
  RasterizeConvex(pts.data(), static_cast<int>(pts.size()), width, height, span);
}

// Number of pixels the polygon owns on an unbounded pixel grid.
long long ConvexPixelCount(const std::vector<cv::Point2d>& pts);

// Convex hull (counter-clockwise in a y-down image, no collinear points).
std::vector<cv::Point2d> ConvexHull(std::vector<cv::Point2d> pts);

}  // namespace aerostack::simulation
