#include "aerostack/geometry/box.h"

#include <gtest/gtest.h>

#include <cmath>

#include "aerostack/geometry/homography.h"

namespace aerostack {
namespace {

constexpr double kTol = 1e-12;

TEST(Box, IoUOfKnownOverlaps) {
  const Box a{0, 0, 10, 10};
  EXPECT_NEAR(IoU(a, a), 1.0, kTol);
  EXPECT_NEAR(IoU(a, {5, 0, 10, 10}), 50.0 / 150.0, kTol);
  EXPECT_NEAR(IoU(a, {10, 0, 10, 10}), 0.0, kTol);  // touching edges
  EXPECT_NEAR(IoU(a, {2, 2, 4, 4}), 16.0 / 100.0, kTol);
  EXPECT_EQ(IoU(a, {0, 0, 0, 5}), 0.0);
}

TEST(Box, IntersectionOverSmallerOfKnownOverlaps) {
  const Box a{0, 0, 10, 10};
  EXPECT_NEAR(IntersectionOverSmaller(a, {2, 2, 4, 4}), 1.0, kTol);  // inside
  EXPECT_NEAR(IntersectionOverSmaller({2, 2, 4, 4}, a), 1.0, kTol);
  EXPECT_NEAR(IntersectionOverSmaller(a, {5, 0, 10, 20}), 50.0 / 100.0, kTol);
  EXPECT_NEAR(IntersectionOverSmaller(a, {10, 0, 10, 10}), 0.0, kTol);  // touching edges
  EXPECT_EQ(IntersectionOverSmaller(a, {0, 0, 0, 5}), 0.0);
}

TEST(OrientedBox, CornersHullAndContainment) {
  OrientedBox ob{{50, 50}, 20, 10, M_PI / 2};  // long axis along +y
  const Box hull = ob.Hull();
  EXPECT_NEAR(hull.w, 10, kTol);
  EXPECT_NEAR(hull.h, 20, kTol);
  EXPECT_TRUE(ob.Contains({50, 59}));
  EXPECT_FALSE(ob.Contains({56, 50}));
  const auto fit = OrientedBoundingBox({{0, 0}, {10, 10}, {5, 6}}, M_PI / 4);
  EXPECT_NEAR(fit.length, std::sqrt(200.0), 1e-9);
  EXPECT_TRUE(fit.Contains({5, 6}, 1e-9));
}

TEST(Geometry, UprightPatchPutsMotionDirectionUp) {
  const cv::Point2d c(100, 200);
  for (double dir : {0.0, 0.7, M_PI / 2, -2.5}) {
    const Affine2 A = ImageFromUprightPatch(c, dir, 100, 300);
    const cv::Point2d centre = Apply(A, {50, 150});
    EXPECT_NEAR(centre.x, c.x, 1e-9);
    EXPECT_NEAR(centre.y, c.y, 1e-9);
    // One pixel up in the patch is one pixel along the motion direction.
    const cv::Point2d up = Apply(A, {50, 149}) - centre;
    EXPECT_NEAR(up.x, std::cos(dir), 1e-9);
    EXPECT_NEAR(up.y, std::sin(dir), 1e-9);
    const Affine2 B = Invert(A);
    const cv::Point2d back = Apply(B, Apply(A, {3, 7}));
    EXPECT_NEAR(back.x, 3, 1e-9);
    EXPECT_NEAR(back.y, 7, 1e-9);
  }
}

TEST(Geometry, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(-M_PI / 2 - 2 * M_PI), -M_PI / 2, 1e-12);
}

}  // namespace
}  // namespace aerostack
