// Scanline rasterisation of convex polygons for the simulator.
// RasterizeConvex decides pixel ownership for the label mask, so the ground
// truth is exact by construction; RasterizeConvexCoverage gives the rendered
// image each pixel's covered area, so edges move by sub-pixel amounts.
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

// The x interval [*xl, *xr] where the horizontal line at y crosses the convex
// polygon `pts` (an edge owns its lower end, not its upper one); false if the
// line misses it.
inline bool SpanAt(const cv::Point2d* pts, int n, double y, double* xl, double* xr) {
  *xl = INFINITY;
  *xr = -INFINITY;
  for (int i = 0; i < n; ++i) {
    const cv::Point2d& a = pts[i];
    const cv::Point2d& b = pts[(i + 1) % n];
    if ((a.y <= y && y < b.y) || (b.y <= y && y < a.y)) {
      const double x = a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y);
      *xl = std::min(*xl, x);
      *xr = std::max(*xr, x);
    }
  }
  return *xl < *xr;
}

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
    double xl, xr;
    if (!SpanAt(pts, n, r, &xl, &xr)) continue;
    const int c0 = std::max(0, static_cast<int>(std::ceil(xl)));
    const int c1 = std::min(width, static_cast<int>(std::ceil(xr)));
    if (c0 < c1) span(r, c0, c1);
  }
}

template <typename SpanFn>
void RasterizeConvex(const std::vector<cv::Point2d>& pts, int width, int height, SpanFn&& span) {
  RasterizeConvex(pts.data(), static_cast<int>(pts.size()), width, height, span);
}

// Anti-aliased rasterisation for the rendered image (the label mask keeps
// RasterizeConvex's pixel-centre ownership). Calls
// cover(row, col_begin, col_end, const float* coverage) for each row of pixels
// the convex polygon touches, clipped to [0, width) x [0, height);
// coverage[c - col_begin] in [0, 1] is the fraction of the pixel's square
// [c - 0.5, c + 0.5) x [r - 0.5, r + 0.5) inside the polygon, exact along x on
// `subrows` evenly spaced lines through the square (a box filter, as a sensor
// pixel integrates light). `scratch` is reused across calls.
template <typename CoverFn>
void RasterizeConvexCoverage(const cv::Point2d* pts, int n, int width, int height, int subrows,
                             std::vector<float>* scratch, CoverFn&& cover) {
  if (n < 3 || subrows < 1 || width < 1) return;
  double ymin = pts[0].y, ymax = pts[0].y;
  for (int i = 1; i < n; ++i) {
    ymin = std::min(ymin, pts[i].y);
    ymax = std::max(ymax, pts[i].y);
  }
  if (!(ymin < ymax)) return;  // also rejects NaN
  if (static_cast<int>(scratch->size()) < width + 1) scratch->assign(width + 1, 0.f);
  float* acc = scratch->data();
  const int r0 = std::max(0, static_cast<int>(std::floor(ymin + 0.5)));
  const int r1 = std::min(height - 1, static_cast<int>(std::floor(ymax + 0.5)));
  const float weight = 1.f / subrows;
  for (int r = r0; r <= r1; ++r) {
    int lo = width, hi = -1;  // touched columns lo..hi
    for (int s = 0; s < subrows; ++s) {
      double xl, xr;
      if (!SpanAt(pts, n, r - 0.5 + (s + 0.5) / subrows, &xl, &xr)) continue;
      // Pixel c covers [c, c + 1) after the half-pixel shift.
      const double a = std::max(0.0, xl + 0.5), b = std::min(static_cast<double>(width), xr + 0.5);
      if (!(a < b)) continue;
      const int ca = static_cast<int>(a), cb = std::min(width - 1, static_cast<int>(b));
      lo = std::min(lo, ca);
      hi = std::max(hi, cb);
      if (ca == cb) {
        acc[ca] += static_cast<float>(b - a) * weight;
        continue;
      }
      acc[ca] += static_cast<float>(ca + 1 - a) * weight;
      for (int c = ca + 1; c < cb; ++c) acc[c] += weight;
      acc[cb] += static_cast<float>(std::max(0.0, b - cb)) * weight;
    }
    if (lo > hi) continue;
    cover(r, lo, hi + 1, acc + lo);
    std::fill(acc + lo, acc + hi + 1, 0.f);
  }
}

template <typename CoverFn>
void RasterizeConvexCoverage(const std::vector<cv::Point2d>& pts, int width, int height,
                             int subrows, std::vector<float>* scratch, CoverFn&& cover) {
  RasterizeConvexCoverage(pts.data(), static_cast<int>(pts.size()), width, height, subrows,
                          scratch, cover);
}

// Number of pixels the polygon owns on an unbounded pixel grid.
long long ConvexPixelCount(const std::vector<cv::Point2d>& pts);

// Convex hull (counter-clockwise in a y-down image, no collinear points).
std::vector<cv::Point2d> ConvexHull(std::vector<cv::Point2d> pts);

}  // namespace aerostack::simulation
