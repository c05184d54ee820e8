#include "aerostack/motion/clustering.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <queue>

namespace aerostack {
namespace {

// Brute force: BFS over the full threshold graph, components numbered in
// order of their smallest member. The position test uses the angle of the
// common direction (atan2, cos/sin), not the implementation's algebra.
std::vector<int> BruteForce(const std::vector<cv::Point2d>& p, const std::vector<cv::Point2d>& v,
                            double d, double dv, double along = -1) {
  if (along < d) along = d;
  auto close = [&](int i, int j) {
    const cv::Point2d a = p[i] - p[j], s = v[i] + v[j];
    if (a.dot(a) <= d * d) return true;
    if (along == d || (s.x == 0 && s.y == 0)) return false;
    const double th = std::atan2(s.y, s.x);
    const double u = a.x * std::cos(th) + a.y * std::sin(th);
    const double w = -a.x * std::sin(th) + a.y * std::cos(th);
    return (u / along) * (u / along) + (w / d) * (w / d) <= 1.0;
  };
  const int n = static_cast<int>(p.size());
  std::vector<int> label(n, -1);
  int next = 0;
  for (int s = 0; s < n; ++s) {
    if (label[s] >= 0) continue;
    std::queue<int> q;
    q.push(s);
    label[s] = next;
    while (!q.empty()) {
      const int i = q.front();
      q.pop();
      for (int j = 0; j < n; ++j) {
        if (label[j] >= 0) continue;
        const cv::Point2d b = v[i] - v[j];
        if (b.dot(b) <= dv * dv && close(i, j)) {
          label[j] = next;
          q.push(j);
        }
      }
    }
    ++next;
  }
  return label;
}

TEST(SingleLinkageTest, EqualsBruteForceOnRandomData) {
  SingleLinkage linkage;
  for (int seed = 1; seed <= 40; ++seed) {
    cv::RNG rng(seed);
    const int n = rng.uniform(1, 600);
    const bool lattice = seed % 4 == 0;  // exact ties at the thresholds
    std::vector<cv::Point2d> p(n), v(n);
    for (int i = 0; i < n; ++i) {
      if (lattice) {
        p[i] = {static_cast<double>(rng.uniform(0, 40)) * 2,
                static_cast<double>(rng.uniform(0, 40)) * 2};
        v[i] = {static_cast<double>(rng.uniform(-2, 3)) * 0.5, 0.0};
      } else {
        p[i] = {rng.uniform(-50.0, 400.0), rng.uniform(0.0, 300.0)};
        v[i] = {rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)};
      }
    }
    const double d = lattice ? 2.0 : rng.uniform(1.0, 20.0);
    const double dv = lattice ? 0.5 : rng.uniform(0.1, 2.0);
    std::vector<int> labels;
    const int count = linkage.Cluster(p, v, d, d, dv, &labels);
    const std::vector<int> expected = BruteForce(p, v, d, dv);
    EXPECT_EQ(labels, expected) << "seed " << seed;
    EXPECT_EQ(count, *std::max_element(expected.begin(), expected.end()) + 1) << "seed " << seed;
  }
}

TEST(SingleLinkageTest, EllipseAlongTheMotionEqualsBruteForce) {
  SingleLinkage linkage;
  for (int seed = 1; seed <= 40; ++seed) {
    cv::RNG rng(100 + seed);
    const int n = rng.uniform(1, 500);
    std::vector<cv::Point2d> p(n), v(n);
    for (int i = 0; i < n; ++i) {
      p[i] = {rng.uniform(0.0, 300.0), rng.uniform(0.0, 200.0)};
      const double a = rng.uniform(0.0, 2 * CV_PI), speed = rng.uniform(0.0, 2.0);
      v[i] = {speed * std::cos(a), speed * std::sin(a)};
    }
    if (seed % 5 == 0) v.assign(n, {0.0, 0.0});  // no direction: Euclidean
    const double d = rng.uniform(1.0, 10.0);
    const double along = d * rng.uniform(1.0, 3.0);
    const double dv = rng.uniform(0.2, 3.0);
    std::vector<int> labels;
    const int count = linkage.Cluster(p, v, d, along, dv, &labels);
    // Points exactly on the ellipse could differ by rounding; with random
    // doubles that has probability ~0.
    const std::vector<int> expected = BruteForce(p, v, d, dv, along);
    EXPECT_EQ(labels, expected) << "seed " << seed;
    EXPECT_EQ(count, *std::max_element(expected.begin(), expected.end()) + 1) << "seed " << seed;
  }
}

TEST(SingleLinkageTest, LinksFartherAlongTheMotionThanAcrossIt) {
  // Two vectors 4 px apart: linked with along = 5 when they move along their
  // offset, not when they move across it; along = d is Euclidean.
  SingleLinkage linkage;
  std::vector<int> labels;
  const std::vector<cv::Point2d> p = {{0, 0}, {4, 0}};
  EXPECT_EQ(linkage.Cluster(p, {{1, 0}, {1, 0}}, 2.0, 5.0, 0.5, &labels), 1);
  EXPECT_EQ(linkage.Cluster(p, {{0, 1}, {0, 1}}, 2.0, 5.0, 0.5, &labels), 2);
  EXPECT_EQ(linkage.Cluster(p, {{1, 0}, {1, 0}}, 2.0, 2.0, 0.5, &labels), 2);
  // At 45 degrees: along 4 cos 45 = 2.83, across 2.83: outside (2.83/2)^2 > 1.
  EXPECT_EQ(linkage.Cluster(p, {{1, 1}, {1, 1}}, 2.0, 5.0, 0.5, &labels), 2);
}

TEST(SingleLinkageTest, ChainsLinkAndVelocityCuts) {
  // A chain of points 1 px apart forms one cluster under d = 1 (single
  // linkage), but a velocity jump in the middle splits it.
  std::vector<cv::Point2d> p, v;
  for (int i = 0; i < 10; ++i) {
    p.emplace_back(i, 0);
    v.emplace_back(i < 5 ? 1.0 : 2.0, 0);
  }
  SingleLinkage linkage;
  std::vector<int> labels;
  EXPECT_EQ(linkage.Cluster(p, v, 1.0, 1.0, 1.5, &labels), 1);
  EXPECT_EQ(linkage.Cluster(p, v, 1.0, 1.0, 0.5, &labels), 2);
  EXPECT_EQ(labels, (std::vector<int>{0, 0, 0, 0, 0, 1, 1, 1, 1, 1}));
  EXPECT_EQ(linkage.Cluster(p, v, 0.5, 0.5, 1.5, &labels), 10);
  EXPECT_EQ(linkage.Cluster({}, {}, 1.0, 1.0, 1.0, &labels), 0);
  EXPECT_TRUE(labels.empty());
  // Zero thresholds: only identical vectors link.
  EXPECT_EQ(
      linkage.Cluster({{1, 1}, {1, 1}, {1, 2}}, {{0, 0}, {0, 0}, {0, 0}}, 0.0, 0.0, 0.0, &labels),
      2);
}

}  // namespace
}  // namespace aerostack
