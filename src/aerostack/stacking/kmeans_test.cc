#include "aerostack/stacking/kmeans.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace aerostack {
namespace {

double SquaredDistance(const cv::Vec4d& a, const cv::Vec4d& b) {
  double d = 0;
  for (int i = 0; i < 4; ++i) d += (a[i] - b[i]) * (a[i] - b[i]);
  return d;
}

// Within-group sum of squared distances to the group means of a labelling.
double Cost(const std::vector<cv::Vec4d>& points, const std::vector<int>& labels, int k) {
  std::vector<cv::Vec4d> sums(static_cast<size_t>(k), cv::Vec4d(0, 0, 0, 0));
  std::vector<int> counts(static_cast<size_t>(k), 0);
  for (size_t j = 0; j < points.size(); ++j) {
    sums[labels[j]] += points[j];
    ++counts[labels[j]];
  }
  double cost = 0;
  for (size_t j = 0; j < points.size(); ++j) {
    cost += SquaredDistance(points[j], sums[labels[j]] * (1.0 / counts[labels[j]]));
  }
  return cost;
}

// Brute force: the least cost over all labellings into k non-empty groups.
double BestCost(const std::vector<cv::Vec4d>& points, int k) {
  const int n = static_cast<int>(points.size());
  std::vector<int> labels(static_cast<size_t>(n), 0);
  double best = std::numeric_limits<double>::infinity();
  while (true) {
    std::vector<int> counts(static_cast<size_t>(k), 0);
    for (int l : labels) ++counts[l];
    bool all = true;
    for (int c : counts) all = all && c > 0;
    if (all) best = std::min(best, Cost(points, labels, k));
    int j = 0;
    while (j < n && ++labels[j] == k) labels[j++] = 0;
    if (j == n) break;
  }
  return best;
}

// Points in k groups around well-separated centres, with Gaussian noise.
std::vector<cv::Vec4d> Groups(int k, int per_group, double spread, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, spread);
  std::vector<cv::Vec4d> points;
  for (int g = 0; g < k; ++g) {
    for (int i = 0; i < per_group; ++i) {
      points.emplace_back(20.0 * g + noise(rng), 7.0 * g + noise(rng), noise(rng),
                          -3.0 * g + noise(rng));
    }
  }
  return points;
}

TEST(KMeansTest, SeparatedGroupsReachTheBruteForceOptimum) {
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const int k = 3;
    const std::vector<cv::Vec4d> points = Groups(k, 3, 2.0, seed);
    // Seeds: one point of each group, as the initialisation seeds at the
    // quantiles along the motion.
    std::vector<cv::Vec4d> centres{points[1], points[4], points[7]};
    std::vector<int> labels;
    KMeans(points, 20, &centres, &labels);
    ASSERT_EQ(labels.size(), points.size());
    EXPECT_NEAR(Cost(points, labels, k), BestCost(points, k), 1e-9);
    for (int g = 0; g < k; ++g) {
      for (int i = 0; i < 3; ++i) EXPECT_EQ(labels[3 * g + i], labels[3 * g]);
    }
  }
}

TEST(KMeansTest, ResultIsAFixedPointOfLloydsIterations) {
  // Overlapping groups from poor seeds: not necessarily the optimum, but at
  // convergence every point is nearest to its own centre and every centre is
  // its points' mean.
  const std::vector<cv::Vec4d> points = Groups(2, 5, 12.0, 7);
  std::vector<cv::Vec4d> centres{points[0], points[1]};
  std::vector<int> labels;
  KMeans(points, 100, &centres, &labels);
  for (size_t j = 0; j < points.size(); ++j) {
    for (int g = 0; g < 2; ++g) {
      EXPECT_LE(SquaredDistance(points[j], centres[labels[j]]),
                SquaredDistance(points[j], centres[g]));
    }
  }
  for (int g = 0; g < 2; ++g) {
    cv::Vec4d sum(0, 0, 0, 0);
    int count = 0;
    for (size_t j = 0; j < points.size(); ++j) {
      if (labels[j] == g) {
        sum += points[j];
        ++count;
      }
    }
    ASSERT_GT(count, 0);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(centres[g][i], sum[i] / count, 1e-9);
  }
  EXPECT_GE(Cost(points, labels, 2), BestCost(points, 2) - 1e-9);
}

TEST(KMeansTest, OneIterationOnlyAssignsAndMovesOnce) {
  // Hand-computed: points 0, 1, 10, 11 on x, seeds at 0 and 1. The first
  // assignment gives {0} and {1, 10, 11}; the centres move to 0 and 22/3.
  std::vector<cv::Vec4d> points{{0, 0, 0, 0}, {1, 0, 0, 0}, {10, 0, 0, 0}, {11, 0, 0, 0}};
  std::vector<cv::Vec4d> centres{points[0], points[1]};
  std::vector<int> labels;
  KMeans(points, 1, &centres, &labels);
  EXPECT_EQ(labels, (std::vector<int>{0, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(centres[0][0], 0.0);
  EXPECT_DOUBLE_EQ(centres[1][0], 22.0 / 3.0);
  // Run to convergence: {0, 1} and {10, 11}.
  centres = {points[0], points[1]};
  KMeans(points, 20, &centres, &labels);
  EXPECT_EQ(labels, (std::vector<int>{0, 0, 1, 1}));
  EXPECT_DOUBLE_EQ(centres[0][0], 0.5);
  EXPECT_DOUBLE_EQ(centres[1][0], 10.5);
}

}  // namespace
}  // namespace aerostack
