#include "aerostack/detection/adaboost.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

SampleSet OneFeature(const std::vector<float>& x, const std::vector<int>& y) {
  SampleSet s;
  s.num_features = 1;
  for (size_t i = 0; i < x.size(); ++i) s.Add(&x[i], y[i]);
  return s;
}

TEST(AdaBoostTest, StumpLeafValuesMatchHandComputation) {
  // x = 0 1 2 3, y = - + - +; balanced weights 1/4 each. Candidate splits:
  // after 0: Z = 2(0 + sqrt(.5*.25)); after 1: 2(.25+.25); after 2: same as
  // after 0. Ties go to the smaller bin, so the split is x >= e with 0 < e <= 1.
  BoostOptions o;
  o.depth = 1;
  o.num_weak = 2;
  o.leaf_epsilon = 1e-3;
  const SampleSet s = OneFeature({0, 1, 2, 3}, {-1, 1, -1, 1});
  BoostSummary summary;
  const BoostedTrees t = TrainRealAdaBoost(o, s, &summary);
  ASSERT_EQ(t.num_trees(), 2);
  const double eps = 1e-3;
  EXPECT_GT(t.node_threshold()[0], 0.0f);
  EXPECT_LE(t.node_threshold()[0], 1.0f);
  const double h_left = 0.5 * std::log(eps / (0.25 + eps));
  const double h_right = 0.5 * std::log((0.5 + eps) / (0.25 + eps));
  EXPECT_NEAR(t.leaf_value()[0], h_left, 1e-6);
  EXPECT_NEAR(t.leaf_value()[1], h_right, 1e-6);
  EXPECT_NEAR(summary.z[0], 2 * std::sqrt(0.5 * 0.25), 1e-12);

  // Second round by hand: w_i = 1/4 exp(-y_i h(x_i)), normalised.
  double w[4] = {0.25 * std::exp(h_left), 0.25 * std::exp(-h_right), 0.25 * std::exp(h_right),
                 0.25 * std::exp(-h_right)};
  const double total = w[0] + w[1] + w[2] + w[3];
  for (double& v : w) v /= total;
  // Splits: after 0 -> L{0-} R{1+,2-,3+}; after 1 -> L{0-,1+} R{2-,3+};
  // after 2 -> L{0-,1+,2-} R{3+}. Pick the smallest Z (first on ties).
  const double z0 = 2 * (0 + std::sqrt((w[1] + w[3]) * w[2]));
  const double z1 = 2 * (std::sqrt(w[1] * w[0]) + std::sqrt(w[3] * w[2]));
  const double z2 = 2 * (std::sqrt(w[1] * (w[0] + w[2])) + 0);
  double pos_l, neg_l, pos_r, neg_r, zbest;
  if (z0 <= z1 && z0 <= z2) {
    zbest = z0, pos_l = 0, neg_l = w[0], pos_r = w[1] + w[3], neg_r = w[2];
  } else if (z1 <= z2) {
    zbest = z1, pos_l = w[1], neg_l = w[0], pos_r = w[3], neg_r = w[2];
  } else {
    zbest = z2, pos_l = w[1], neg_l = w[0] + w[2], pos_r = w[3], neg_r = 0;
  }
  EXPECT_NEAR(summary.z[1], zbest, 1e-9);
  EXPECT_NEAR(t.leaf_value()[2], 0.5 * std::log((pos_l + eps) / (neg_l + eps)), 1e-6);
  EXPECT_NEAR(t.leaf_value()[3], 0.5 * std::log((pos_r + eps) / (neg_r + eps)), 1e-6);
}

TEST(AdaBoostTest, DepthTwoTreeOnSeparableTinySetHasExactLeaves) {
  // Two features; class + iff f0 >= 1 and f1 >= 1 (an AND, which one depth-2
  // tree represents exactly). Weights: 1 positive (1/2), 3 negatives (1/6).
  SampleSet s;
  s.num_features = 2;
  const float x[4][2] = {{0, 0}, {0, 1}, {1, 0}, {1, 1}};
  const int y[4] = {-1, -1, -1, 1};
  for (int i = 0; i < 4; ++i) s.Add(x[i], y[i]);
  BoostOptions o;
  o.depth = 2;
  o.num_weak = 1;
  o.leaf_epsilon = 1e-3;
  BoostSummary summary;
  const BoostedTrees t = TrainRealAdaBoost(o, s, &summary);
  // Root: f0 and f1 tie (Z = 2 sqrt(.5 * 1/6) on the right side); f0 wins.
  EXPECT_EQ(t.node_feature()[0], 0);
  // Every leaf is pure: one sample each with weights 1/6, 1/6, 1/6, 1/2.
  const double eps = 1e-3;
  double score[4];
  for (int i = 0; i < 4; ++i) score[i] = t.Score(x[i]);
  EXPECT_NEAR(score[3], 0.5 * std::log((0.5 + eps) / eps), 1e-5);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(score[i], 0.5 * std::log(eps / (1.0 / 6 + eps)), 1e-5);
  EXPECT_EQ(summary.training_error.back(), 0.0);
}

SampleSet Xor(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  SampleSet s;
  s.num_features = 3;  // third feature is noise
  for (int i = 0; i < n; ++i) {
    const float x[3] = {u(rng), u(rng), u(rng)};
    s.Add(x, x[0] * x[1] > 0 ? 1 : -1);
  }
  return s;
}

TEST(AdaBoostTest, XorIsLearnedByDepthTwoTreesNotByStumps) {
  const SampleSet s = Xor(400, 11);
  BoostOptions o;
  o.num_weak = 64;
  BoostSummary deep;
  TrainRealAdaBoost(o, s, &deep);
  EXPECT_LT(deep.training_error.back(), 0.02);
  EXPECT_LT(deep.training_error.back(), deep.training_error.front());
  o.depth = 1;
  BoostSummary stumps;
  TrainRealAdaBoost(o, s, &stumps);
  EXPECT_GT(stumps.training_error.back(), 0.2);  // additive stumps cannot fit XOR
}

TEST(AdaBoostTest, TrainingErrorFallsOnNoisySeparableData) {
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0, 1);
  SampleSet s;
  s.num_features = 4;
  for (int i = 0; i < 600; ++i) {
    const int y = i % 2 ? 1 : -1;
    float x[4];
    for (float& v : x) v = g(rng) + 0.8f * y;
    s.Add(x, y);
  }
  BoostOptions o;
  o.num_weak = 100;
  BoostSummary summary;
  TrainRealAdaBoost(o, s, &summary);
  EXPECT_LT(summary.training_error.back(), 0.5 * summary.training_error.front());
  for (double z : summary.z) EXPECT_LT(z, 1.0);  // every weak learner helps: Z < 1
}

TEST(AdaBoostTest, CascadeEqualsFullSumWhenWindowPasses) {
  const SampleSet s = Xor(300, 2);
  BoostOptions o;
  o.num_weak = 40;
  const BoostedTrees t = TrainRealAdaBoost(o, s);
  int passed = 0, rejected = 0;
  for (int i = 0; i < s.size(); ++i) {
    const double full = t.Score(s.row(i));
    double cascade = 0;
    if (t.ScoreCascade(s.row(i), nullptr, -1.0, &cascade)) {
      ++passed;
      EXPECT_EQ(cascade, full);
    } else {
      ++rejected;
      EXPECT_LE(cascade, -1.0);
      // The exit is the first prefix sum at or below the threshold.
      double prefix = 0;
      BoostedTrees prefix_model = t;
      for (int k = 1; k <= t.num_trees(); ++k) {
        prefix_model = t;
        prefix_model.Truncate(k);
        prefix = prefix_model.Score(s.row(i));
        if (prefix <= -1.0) break;
      }
      EXPECT_NEAR(cascade, prefix, 1e-9);
    }
  }
  EXPECT_GT(passed, 0);
  EXPECT_GT(rejected, 0);
}

TEST(AdaBoostTest, OffsetsLookupEqualsDenseFeatures) {
  const SampleSet s = Xor(100, 9);
  BoostOptions o;
  o.num_weak = 10;
  const BoostedTrees t = TrainRealAdaBoost(o, s);
  // Feature f stored at position 5 * f + 2 of a sparse buffer.
  const int32_t offsets[3] = {2, 7, 12};
  for (int i = 0; i < s.size(); ++i) {
    float buffer[15] = {};
    for (int f = 0; f < 3; ++f) buffer[offsets[f]] = s.row(i)[f];
    EXPECT_EQ(t.Score(buffer, offsets), t.Score(s.row(i)));
  }
}

TEST(AdaBoostTest, TrainingIsDeterministic) {
  const SampleSet s = Xor(500, 4);
  BoostOptions o;
  o.num_weak = 20;
  EXPECT_TRUE(TrainRealAdaBoost(o, s) == TrainRealAdaBoost(o, s));
}

TEST(AdaBoostTest, OneClassOnlyIsAnError) {
  const SampleSet s = OneFeature({0, 1}, {1, 1});
  EXPECT_THROW(TrainRealAdaBoost(BoostOptions{}, s), Error);
}

}  // namespace
}  // namespace aerostack
