#include "aerostack/util/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace aerostack {
namespace {

// Oracle: sort a copy and take the middle (mean of the two middle ones).
double SortedMedian(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TEST(MedianTest, HandComputedCases) {
  std::vector<double> one{4};
  EXPECT_EQ(Median(&one), 4);
  std::vector<double> two{3, 1};
  EXPECT_EQ(Median(&two), 2);
  std::vector<double> odd{5, -1, 3, 3, 9};
  EXPECT_EQ(Median(&odd), 3);
  std::vector<double> even{10, 0, 4, 6};
  EXPECT_EQ(Median(&even), 5);
}

TEST(MedianTest, MatchesSortingOnRandomAndTiedData) {
  std::mt19937 rng(7);
  for (int n = 1; n <= 60; ++n) {
    SCOPED_TRACE(n);
    std::uniform_int_distribution<int> few(0, 3);  // many ties
    std::normal_distribution<double> spread(0, 100);
    std::vector<double> v(static_cast<size_t>(n));
    for (double& x : v) x = n % 2 == 0 ? few(rng) : spread(rng);
    const double expected = SortedMedian(v);
    EXPECT_EQ(Median(&v), expected);
  }
}

}  // namespace
}  // namespace aerostack
