// Tests of the anti-aliased rasteriser against independent expectations:
// per-pixel coverage of a rectangle from its interval overlaps, the total
// coverage of random convex polygons against the shoelace area, and the
// coverage-weighted centroid moving with a sub-pixel shift (the
// property that lets a rendered edge move 0.2 px instead of 0 or 1 px).
#include "aerostack/simulation/raster.h"

#include <gtest/gtest.h>

#include <random>

namespace aerostack::simulation {
namespace {

constexpr int kW = 64, kH = 48;

// Coverage image of a polygon (kH x kW, row-major).
std::vector<double> Coverage(const std::vector<cv::Point2d>& poly, int subrows) {
  std::vector<double> out(kW * kH, 0.0);
  std::vector<float> scratch;
  RasterizeConvexCoverage(poly, kW, kH, subrows, &scratch,
                          [&](int r, int c0, int c1, const float* a) {
                            ASSERT_GE(r, 0);
                            ASSERT_LT(r, kH);
                            ASSERT_GE(c0, 0);
                            ASSERT_LE(c1, kW);
                            for (int c = c0; c < c1; ++c) {
                              EXPECT_GE(a[c - c0], 0.f);
                              EXPECT_LE(a[c - c0], 1.f + 1e-6f);
                              out[r * kW + c] += a[c - c0];
                            }
                          });
  return out;
}

double Overlap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

double ShoelaceArea(const std::vector<cv::Point2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const cv::Point2d& u = p[i];
    const cv::Point2d& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * std::fabs(a);
}

TEST(RasterCoverageTest, RectangleCoverageIsTheProductOfIntervalOverlaps) {
  // y edges on sub-row boundaries (subrows = 4: multiples of 0.25 from -0.5)
  // make the vertical sampling exact too.
  const double x0 = 10.37, x1 = 23.81, y0 = 5.0, y1 = 17.25;
  const std::vector<cv::Point2d> rect = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  const std::vector<double> cov = Coverage(rect, 4);
  for (int r = 0; r < kH; ++r) {
    for (int c = 0; c < kW; ++c) {
      const double expected =
          Overlap(x0, x1, c - 0.5, c + 0.5) * Overlap(y0, y1, r - 0.5, r + 0.5);
      EXPECT_NEAR(cov[r * kW + c], expected, 1e-5) << "pixel " << c << "," << r;
    }
  }
}

TEST(RasterCoverageTest, TotalCoverageMatchesTheAreaOfRandomConvexPolygons) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(2.0, 60.0), yy(2.0, 44.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<cv::Point2d> pts;
    for (int i = 0; i < 8; ++i) pts.push_back({pos(rng), yy(rng)});
    const std::vector<cv::Point2d> hull = ConvexHull(pts);
    const std::vector<double> cov = Coverage(hull, 8);
    double total = 0;
    double ymin = 1e9, ymax = -1e9;
    for (double v : cov) total += v;
    for (const auto& p : hull) {
      ymin = std::min(ymin, p.y);
      ymax = std::max(ymax, p.y);
    }
    // Sampling error: at most the width of a sub-row band at each of the
    // ~(ymax - ymin) rows' two polygon edges; in practice far less.
    EXPECT_NEAR(total, ShoelaceArea(hull), 0.05 * (ymax - ymin) + 0.5) << "trial " << trial;
  }
}

TEST(RasterCoverageTest, CentroidFollowsSubPixelShiftsAndHardEdgesDoNot) {
  const std::vector<cv::Point2d> base = {{20.3, 10.2}, {31.7, 12.9}, {28.4, 30.6}, {17.1, 26.0}};
  auto centroid_x = [&](double dx) {
    std::vector<cv::Point2d> p = base;
    for (auto& q : p) q.x += dx;
    const std::vector<double> cov = Coverage(p, 4);
    double m = 0, mx = 0;
    for (int r = 0; r < kH; ++r)
      for (int c = 0; c < kW; ++c) {
        m += cov[r * kW + c];
        mx += c * cov[r * kW + c];
      }
    return mx / m;
  };
  auto hard_centroid_x = [&](double dx) {
    std::vector<cv::Point2d> p = base;
    for (auto& q : p) q.x += dx;
    double m = 0, mx = 0;
    RasterizeConvex(p, kW, kH, [&](int, int c0, int c1) {
      for (int c = c0; c < c1; ++c) {
        m += 1;
        mx += c;
      }
    });
    return mx / m;
  };
  const double c0 = centroid_x(0.0);
  for (double dx : {0.1, 0.2, 0.35, 0.5, 0.8}) {
    // Not exact: a partly covered pixel counts at its centre, not at the
    // centroid of its covered part (an error of well under 0.01 px).
    EXPECT_NEAR(centroid_x(dx) - c0, dx, 0.005) << "shift " << dx;
  }
  // The hard-edged fill moves in whole-pixel steps per row: somewhere along
  // the way it is off by much more than the anti-aliased one.
  double worst = 0;
  const double h0 = hard_centroid_x(0.0);
  for (double dx : {0.1, 0.2, 0.35, 0.5, 0.8}) {
    worst = std::max(worst, std::fabs(hard_centroid_x(dx) - h0 - dx));
  }
  EXPECT_GT(worst, 0.02);
}

TEST(RasterCoverageTest, ClipsToTheImageAndIgnoresDegeneratePolygons) {
  const std::vector<cv::Point2d> big = {{-10, -10}, {100, -10}, {100, 100}, {-10, 100}};
  const std::vector<double> cov = Coverage(big, 2);
  for (double v : cov) EXPECT_NEAR(v, 1.0, 1e-6);
  const std::vector<cv::Point2d> line = {{1, 1}, {5, 1}, {9, 1}};
  for (double v : Coverage(line, 4)) EXPECT_EQ(v, 0.0);
  const std::vector<cv::Point2d> nan = {{1, 1}, {NAN, 3}, {4, 9}};
  for (double v : Coverage(nan, 4)) EXPECT_EQ(v, 0.0);
}

}  // namespace
}  // namespace aerostack::simulation
