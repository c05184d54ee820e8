#include "aerostack/util/hungarian.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace aerostack {
namespace {

// Oracle: the best total over every partial one-to-one matching of allowed
// pairs, by exhaustive recursion over rows.
double BruteForceBest(const std::vector<double>& w, const std::vector<char>& allowed, int rows,
                      int cols, int row, std::vector<char>* col_used) {
  if (row == rows) return 0.0;
  double best = BruteForceBest(w, allowed, rows, cols, row + 1, col_used);  // row unmatched
  for (int c = 0; c < cols; ++c) {
    const size_t k = static_cast<size_t>(row) * cols + c;
    if ((*col_used)[c] || !allowed[k]) continue;
    (*col_used)[c] = 1;
    best = std::max(best, w[k] + BruteForceBest(w, allowed, rows, cols, row + 1, col_used));
    (*col_used)[c] = 0;
  }
  return best;
}

void ExpectValidAndOptimal(const std::vector<double>& w, const std::vector<char>& allowed, int rows,
                           int cols, const std::string& what) {
  const std::vector<AssignmentPair> pairs = MaxWeightAssignment(w, allowed, rows, cols);
  std::vector<char> row_used(rows, 0), col_used(cols, 0);
  for (const auto& p : pairs) {
    ASSERT_GE(p.row, 0) << what;
    ASSERT_LT(p.row, rows) << what;
    ASSERT_GE(p.col, 0) << what;
    ASSERT_LT(p.col, cols) << what;
    EXPECT_TRUE(allowed[static_cast<size_t>(p.row) * cols + p.col]) << what;
    EXPECT_FALSE(row_used[p.row]) << what;
    EXPECT_FALSE(col_used[p.col]) << what;
    row_used[p.row] = col_used[p.col] = 1;
  }
  std::vector<char> scratch(cols, 0);
  const double best = BruteForceBest(w, allowed, rows, cols, 0, &scratch);
  EXPECT_NEAR(AssignmentWeight(w, cols, pairs), best, 1e-9) << what;
}

TEST(HungarianTest, EmptyShapes) {
  EXPECT_TRUE(MaxWeightAssignment({}, {}, 0, 0).empty());
  EXPECT_TRUE(MaxWeightAssignment({}, {}, 0, 3).empty());
  EXPECT_TRUE(MaxWeightAssignment({}, {}, 4, 0).empty());
  EXPECT_TRUE(MaxWeightAssignment({0.5, 0.7}, {0, 0}, 1, 2).empty());
}

TEST(HungarianTest, PrefersLargerTotalOverGreedy) {
  // Greedy would take (0,0)=0.9 and leave nothing; optimum is 0.8 + 0.8.
  const std::vector<double> w = {0.9, 0.8, 0.8, 0.0};
  const std::vector<char> allowed = {1, 1, 1, 0};
  const auto pairs = MaxWeightAssignment(w, allowed, 2, 2);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].row, 0);
  EXPECT_EQ(pairs[0].col, 1);
  EXPECT_EQ(pairs[1].row, 1);
  EXPECT_EQ(pairs[1].col, 0);
}

TEST(HungarianTest, MatchesBruteForceOnRandomMatrices) {
  const unsigned seed = 20170101;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> shape(1, 6);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 3000; ++trial) {
    const int rows = shape(rng), cols = shape(rng);
    const bool ties = trial % 2 == 0;  // few distinct values -> many ties
    std::vector<double> w(static_cast<size_t>(rows) * cols);
    std::vector<char> allowed(w.size());
    for (size_t k = 0; k < w.size(); ++k) {
      w[k] = ties ? std::uniform_int_distribution<int>(1, 3)(rng) / 10.0 : unit(rng);
      allowed[k] = unit(rng) < 0.7;
    }
    ExpectValidAndOptimal(w, allowed, rows, cols,
                          "seed " + std::to_string(seed) + " trial " + std::to_string(trial) +
                              " shape " + std::to_string(rows) + "x" + std::to_string(cols));
  }
}

TEST(HungarianTest, AllEqualWeightsGiveMaximalCardinality) {
  for (int rows = 1; rows <= 5; ++rows) {
    for (int cols = 1; cols <= 5; ++cols) {
      std::vector<double> w(static_cast<size_t>(rows) * cols, 0.5);
      std::vector<char> allowed(w.size(), 1);
      EXPECT_EQ(MaxWeightAssignment(w, allowed, rows, cols).size(),
                static_cast<size_t>(std::min(rows, cols)));
    }
  }
}

TEST(HungarianTest, LargerMatrixMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int rows = 8, cols = 7;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> w(rows * cols);
    std::vector<char> allowed(w.size());
    for (size_t k = 0; k < w.size(); ++k) {
      w[k] = unit(rng);
      allowed[k] = unit(rng) < 0.5;
    }
    ExpectValidAndOptimal(w, allowed, rows, cols, "8x7 trial " + std::to_string(trial));
  }
}

}  // namespace
}  // namespace aerostack
