#include "aerostack/tracking/kalman.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace aerostack {
namespace {

constexpr double kTolPx = 1e-6;

// Oracle for the Jacobian: central finite differences of Apply().
TEST(HomographyJacobian, MatchesFiniteDifferences) {
  const Homography H(1.02, 0.05, 3.0, -0.04, 0.98, -2.0, 1e-4, -2e-4, 1.0);
  const cv::Point2d p(300, 200);
  const cv::Matx22d J = HomographyJacobian(H, p);
  const double h = 1e-4;
  const cv::Point2d dx = (Apply(H, p + cv::Point2d(h, 0)) - Apply(H, p - cv::Point2d(h, 0))) / (2 * h);
  const cv::Point2d dy = (Apply(H, p + cv::Point2d(0, h)) - Apply(H, p - cv::Point2d(0, h))) / (2 * h);
  EXPECT_NEAR(J(0, 0), dx.x, 1e-6);
  EXPECT_NEAR(J(1, 0), dx.y, 1e-6);
  EXPECT_NEAR(J(0, 1), dy.x, 1e-6);
  EXPECT_NEAR(J(1, 1), dy.y, 1e-6);
}

// Exact measurements of an object at constant velocity, at irregular times:
// the filter's velocity converges to the true one, in px/s.
TEST(ConstantVelocityFilter, RecoversVelocityAtIrregularTimes) {
  const cv::Point2d v(40, -25);  // px/s
  const cv::Point2d p0(100, 200);
  ConstantVelocityFilter f(p0, 5.0, 1.0, 200.0);
  double t = 0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> step(0.02, 0.12);
  for (int i = 0; i < 60; ++i) {
    const double dt = step(rng);
    t += dt;
    f.Predict(dt);
    f.Update(p0 + v * t);
  }
  EXPECT_NEAR(f.velocity().x, v.x, 0.5);
  EXPECT_NEAR(f.velocity().y, v.y, 0.5);
  EXPECT_NEAR(f.position().x, p0.x + v.x * t, 0.2);
}

// A pure camera rotation by 90 deg turns position and velocity with it.
TEST(ConstantVelocityFilter, WarpRotatesPositionAndVelocity) {
  ConstantVelocityFilter f({10, 0}, 5.0, 1.0, 200.0);
  f.Predict(0.1);
  f.Update({12, 0});  // some velocity along +x
  const cv::Point2d v = f.velocity();
  const Homography R(0, -1, 0, 1, 0, 0, 0, 0, 1);  // (x, y) -> (-y, x)
  f.WarpBy(R);
  EXPECT_NEAR(f.position().x, 0.0, 1e-3);
  EXPECT_NEAR(f.velocity().x, -v.y, kTolPx);
  EXPECT_NEAR(f.velocity().y, v.x, kTolPx);
  // The covariance is rotated too: the gate is the same for rotated points.
  ConstantVelocityFilter g({10, 0}, 5.0, 1.0, 200.0);
  g.Predict(0.1);
  g.Update({12, 0});
  const cv::Point2d pg = g.position();
  const cv::Point2d pf = f.position();
  EXPECT_NEAR(g.Mahalanobis2(pg + cv::Point2d(3, 1)), f.Mahalanobis2(pf + cv::Point2d(-1, 3)),
              1e-9);
}

TEST(ConstantVelocityFilter, MahalanobisOfPredictionIsZeroAndGrowsWithTime) {
  ConstantVelocityFilter f({0, 0}, 5.0, 2.0, 50.0);
  EXPECT_NEAR(f.Mahalanobis2({0, 0}), 0.0, 1e-12);
  // Innovation variance 2 * sigma^2 right after initialisation: d^2 = 4^2 / 8.
  EXPECT_NEAR(f.Mahalanobis2({4, 0}), 16.0 / 8.0, 1e-9);
  f.Predict(0.5);
  EXPECT_LT(f.Mahalanobis2({4, 0}), 16.0 / 8.0);
}

}  // namespace
}  // namespace aerostack
