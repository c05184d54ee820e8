#include "aerostack/detection/lbp_gradient.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {
namespace {

constexpr float kTolerance = 1e-3f;

// Bilinear sample with replicated borders, straight from the definition.
double Sample(const cv::Mat& gray, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x + 1e-12)),
            y0 = static_cast<int>(std::floor(y + 1e-12));
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int c, int r) {
    c = std::clamp(c, 0, gray.cols - 1);
    r = std::clamp(r, 0, gray.rows - 1);
    return static_cast<double>(gray.at<uint8_t>(r, c));
  };
  return (1 - fx) * (1 - fy) * at(x0, y0) + fx * (1 - fy) * at(x0 + 1, y0) +
         (1 - fx) * fy * at(x0, y0 + 1) + fx * fy * at(x0 + 1, y0 + 1);
}

// Brute-force reference of the LBP / CLBP magnitude of one pixel.
double ReferenceMagnitude(const GradientOptions& o, const cv::Mat& gray, int x, int y) {
  const int n = o.lbp_points;
  std::vector<double> g(n);
  for (int p = 0; p < n; ++p) {
    const double phi = 2 * std::numbers::pi * p / n;
    g[p] = Sample(gray, x + o.lbp_radius * std::cos(phi), y - o.lbp_radius * std::sin(phi));
  }
  const double gc = gray.at<uint8_t>(y, x);
  if (o.op == GradientOperator::kClbp) {
    double sum = 0;
    for (double v : g) sum += std::abs(v - gc);
    return sum / n;
  }
  double mean = gc;
  for (double v : g) mean += v;
  mean /= n + 1;
  std::vector<bool> s(n);
  for (int p = 0; p < n; ++p) s[p] = g[p] >= mean + o.lbp_tolerance;
  int transitions = 0;
  for (int p = 0; p < n; ++p) transitions += s[p] != s[(p + 1) % n];
  if (transitions != 2) return 0;
  double bright = 0, dark = 0;
  int nb = 0;
  for (int p = 0; p < n; ++p) {
    if (s[p]) {
      bright += g[p];
      ++nb;
    } else {
      dark += g[p];
    }
  }
  return bright / nb - dark / (n - nb);
}

cv::Mat RandomTexture(int rows, int cols, unsigned seed, double blur_sigma) {
  cv::Mat img(rows, cols, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  if (blur_sigma > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), blur_sigma);
  return img;
}

cv::Mat VerticalStep(int rows, int cols, int step_col, uint8_t left, uint8_t right) {
  cv::Mat img(rows, cols, CV_8UC1, cv::Scalar(left));
  img.colRange(step_col, cols).setTo(right);
  return img;
}

TEST(LbpGradient, EnumRoundTrips) {
  for (GradientOperator op :
       {GradientOperator::kLbp, GradientOperator::kSobel, GradientOperator::kClbp}) {
    GradientOperator parsed = GradientOperator::kLbp;
    ASSERT_TRUE(FromString(ToString(op), &parsed));
    EXPECT_EQ(parsed, op);
  }
  GradientOperator parsed = GradientOperator::kSobel;
  EXPECT_FALSE(FromString("canny", &parsed));
  EXPECT_EQ(parsed, GradientOperator::kSobel);
}

TEST(LbpGradient, MatchesBruteForceOnTextures) {
  struct Case {
    GradientOperator op;
    int points;
    double radius;
    double tolerance;
  };
  const std::vector<Case> cases = {
      {GradientOperator::kLbp, 8, 1.5, 0.0},  {GradientOperator::kLbp, 8, 1.0, 2.0},
      {GradientOperator::kLbp, 16, 2.0, 0.0}, {GradientOperator::kLbp, 12, 2.7, 1.0},
      {GradientOperator::kClbp, 8, 1.5, 0.0}, {GradientOperator::kClbp, 16, 2.5, 0.0}};
  for (const double blur : {0.0, 1.2}) {
    const cv::Mat img = RandomTexture(23, 31, 7, blur);
    for (const Case& c : cases) {
      GradientOptions o;
      o.op = c.op;
      o.lbp_points = c.points;
      o.lbp_radius = c.radius;
      o.lbp_tolerance = c.tolerance;
      cv::Mat m;
      ComputeGradientMagnitude(o, img, &m);
      ASSERT_EQ(m.type(), CV_32FC1);
      ASSERT_EQ(m.size(), img.size());
      int mismatches = 0;
      for (int y = 0; y < img.rows; ++y) {
        for (int x = 0; x < img.cols; ++x) {
          const double ref = ReferenceMagnitude(o, img, x, y);
          if (std::abs(m.at<float>(y, x) - ref) > kTolerance) ++mismatches;
        }
      }
      // Float rounding can flip s_p for a sample sitting exactly on the
      // threshold; allow a handful of such pixels out of 713.
      EXPECT_LE(mismatches, 3) << ToString(c.op) << " P=" << c.points << " R=" << c.radius
                               << " t=" << c.tolerance << " blur=" << blur;
    }
  }
}

TEST(LbpGradient, SobelMatchesDefinition) {
  const cv::Mat img = RandomTexture(17, 19, 3, 0.8);
  GradientOptions o;
  o.op = GradientOperator::kSobel;
  cv::Mat m;
  ComputeGradientMagnitude(o, img, &m);
  auto at = [&](int c, int r) {
    return static_cast<double>(
        img.at<uint8_t>(std::clamp(r, 0, img.rows - 1), std::clamp(c, 0, img.cols - 1)));
  };
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      double gx = 0, gy = 0;
      for (int d = -1; d <= 1; ++d) {
        const double w = d == 0 ? 2 : 1;
        gx += w * (at(x + 1, y + d) - at(x - 1, y + d));
        gy += w * (at(x + d, y + 1) - at(x + d, y - 1));
      }
      EXPECT_NEAR(m.at<float>(y, x), std::hypot(gx, gy) / 4, kTolerance) << x << "," << y;
    }
  }
}

TEST(LbpGradient, StepEdgeGivesStepHeightBesideTheStep) {
  const int step_col = 10;
  for (const auto& [left, right] : std::vector<std::pair<int, int>>{{40, 200}, {180, 60}}) {
    const cv::Mat img = VerticalStep(12, 21, step_col, left, right);
    const float height = static_cast<float>(std::abs(right - left));
    for (GradientOperator op : {GradientOperator::kLbp, GradientOperator::kSobel}) {
      GradientOptions o;
      o.op = op;
      cv::Mat m;
      ComputeGradientMagnitude(o, img, &m);
      for (int y = 0; y < img.rows; ++y) {
        EXPECT_NEAR(m.at<float>(y, step_col - 1), height, kTolerance) << ToString(op);
        EXPECT_NEAR(m.at<float>(y, step_col), height, kTolerance) << ToString(op);
        // Far from the step the image is flat.
        EXPECT_EQ(m.at<float>(y, 2), 0.0f) << ToString(op);
        EXPECT_EQ(m.at<float>(y, 18), 0.0f) << ToString(op);
        // The response peaks at the step.
        for (int x = 0; x < img.cols; ++x) EXPECT_LE(m.at<float>(y, x), height + kTolerance);
      }
    }
  }
}

TEST(LbpGradient, ClbpOnStepEdgeCountsNeighboursAcross) {
  // P = 8, R = 1.5: beside the step three of the eight samples (phi = 0 and
  // +-45 degrees) lie fully on the other side, so M = 3/8 * height.
  const cv::Mat img = VerticalStep(9, 21, 10, 50, 130);
  GradientOptions o;
  o.op = GradientOperator::kClbp;
  cv::Mat m;
  ComputeGradientMagnitude(o, img, &m);
  EXPECT_NEAR(m.at<float>(4, 9), 3.0 / 8.0 * 80.0, kTolerance);
  EXPECT_NEAR(m.at<float>(4, 10), 3.0 / 8.0 * 80.0, kTolerance);
}

TEST(LbpGradient, FlatImageIsZero) {
  for (GradientOperator op :
       {GradientOperator::kLbp, GradientOperator::kSobel, GradientOperator::kClbp}) {
    GradientOptions o;
    o.op = op;
    cv::Mat m;
    ComputeGradientMagnitude(o, cv::Mat(15, 15, CV_8UC1, cv::Scalar(93)), &m);
    EXPECT_EQ(cv::countNonZero(m), 0) << ToString(op);
  }
}

TEST(LbpGradient, NoiseOnlyTextureIsMostlyZeroAndWeak) {
  // Flat grey plus Gaussian sensor noise (sigma 4 grey levels): no edges, so
  // the LBP operator must answer 0 for most pixels, and far below the
  // response of a modest 40-level step.
  cv::Mat img(64, 64, CV_8UC1);
  cv::RNG rng(11);
  cv::Mat noise(64, 64, CV_32FC1);
  rng.fill(noise, cv::RNG::NORMAL, 120, 4);
  noise.convertTo(img, CV_8U);
  GradientOptions o;
  o.op = GradientOperator::kLbp;
  cv::Mat m;
  ComputeGradientMagnitude(o, img, &m);
  // For i.i.d. samples 56 of the 256 patterns of P = 8 have U == 2 (22 %);
  // bilinear mixing correlates neighbours, which must not push this up.
  const double nonzero_fraction = cv::countNonZero(m) / static_cast<double>(m.total());
  EXPECT_LT(nonzero_fraction, 0.25);
  double max_value = 0;
  cv::minMaxLoc(m, nullptr, &max_value);
  EXPECT_LT(max_value, 40.0);
}

TEST(LbpGradient, OptionsRejectAbsurdValues) {
  GradientOptions o;
  EXPECT_NO_THROW(o.Check());
  o.lbp_points = 2;
  EXPECT_THROW(o.Check(), Error);
  o = GradientOptions();
  o.lbp_radius = 0.2;
  EXPECT_THROW(o.Check(), Error);
  OptionSet set(GradientOptions::kSection);
  o = GradientOptions();
  o.DescribeFields(&set);
  set.SetFromText("gradient", "sobel");
  EXPECT_EQ(o.op, GradientOperator::kSobel);
  EXPECT_THROW(set.SetFromText("gradient", "canny"), Error);
}

}  // namespace
}  // namespace aerostack
