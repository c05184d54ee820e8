#include "aerostack/registration/homography_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

namespace aerostack {
namespace {

const cv::Size kImage(1280, 720);

// Largest distance between the image corners mapped by A and by B.
double CornerError(const Homography& A, const Homography& B) {
  const auto a = MappedCorners(A, kImage.width, kImage.height);
  const auto b = MappedCorners(B, kImage.width, kImage.height);
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, cv::norm(a[i] - b[i]));
  return worst;
}

Homography TestHomography() {
  const double angle = 0.01;
  return Homography(std::cos(angle) * 1.01, -std::sin(angle), 3.5,    //
                    std::sin(angle), std::cos(angle) * 1.005, -2.25,  //
                    2e-6, -1e-6, 1.0);
}

void MakeCorrespondences(const Homography& H, int n, int outliers, double noise, int seed,
                         std::vector<cv::Point2f>* prev, std::vector<cv::Point2f>* curr) {
  cv::RNG rng(seed);
  for (int i = 0; i < n; ++i) {
    const cv::Point2d p(rng.uniform(0.0, 1280.0), rng.uniform(0.0, 720.0));
    cv::Point2d q = Apply(H, p);
    if (i < outliers) {
      q += cv::Point2d(rng.uniform(-40.0, 40.0), rng.uniform(-40.0, 40.0));
    } else {
      q += cv::Point2d(rng.gaussian(noise), rng.gaussian(noise));
    }
    prev->emplace_back(p);
    curr->emplace_back(q);
  }
}

TEST(HomographyEstimatorTest, ExactCorrespondences) {
  RegistrationOptions options;
  std::vector<cv::Point2f> prev, curr;
  MakeCorrespondences(TestHomography(), 500, 0, 0.0, 1, &prev, &curr);
  std::vector<uchar> mask;
  const HomographyEstimate est = EstimateHomography(options, prev, curr, kImage, &mask);
  ASSERT_TRUE(est.success) << est.failure;
  EXPECT_LT(CornerError(est.H_curr_from_prev, TestHomography()), 1e-3);
  EXPECT_EQ(est.inliers, 500);
  EXPECT_LT(est.median_residual_px, 1e-3);
}

TEST(HomographyEstimatorTest, NoiseAndOutliers) {
  RegistrationOptions options;
  std::vector<cv::Point2f> prev, curr;
  MakeCorrespondences(TestHomography(), 2000, 600, 0.1, 2, &prev, &curr);
  std::vector<uchar> mask;
  const HomographyEstimate est = EstimateHomography(options, prev, curr, kImage, &mask);
  ASSERT_TRUE(est.success) << est.failure;
  EXPECT_LT(CornerError(est.H_curr_from_prev, TestHomography()), 0.05);
  int outliers_accepted = 0, inliers_rejected = 0;
  for (int i = 0; i < 2000; ++i) {
    const double err =
        cv::norm(cv::Point2d(curr[i]) - Apply(TestHomography(), cv::Point2d(prev[i])));
    if (err > 1.5 && mask[i]) ++outliers_accepted;
    if (err < 0.5 && !mask[i]) ++inliers_rejected;
  }
  EXPECT_EQ(outliers_accepted, 0);
  EXPECT_EQ(inliers_rejected, 0);
  // The median of |N(0, 0.1^2 I)| residuals is 0.1 * sqrt(2 ln 2) ~ 0.118.
  EXPECT_NEAR(est.median_residual_px, 0.118, 0.02);
}

// 8,000 tracks, a fifth of them outliers: the robust fit on a 1,500-track
// subset, refined on every inlier, is as close to the true homography as
// the fit on all of them (least squares over 6,400 inliers at 0.2 px noise;
// the subset alone would be about sqrt(6400 / 1200) = 2.3 times farther),
// and finds the same inliers.
TEST(HomographyEstimatorTest, SubsetFitRefinedOnAllInliers) {
  std::vector<cv::Point2f> prev, curr;
  MakeCorrespondences(TestHomography(), 8000, 1600, 0.2, 4, &prev, &curr);
  RegistrationOptions all, subset;
  all.fit_max_correspondences = 0;
  subset.fit_max_correspondences = 1500;
  std::vector<uchar> mask_all, mask_subset;
  const HomographyEstimate a = EstimateHomography(all, prev, curr, kImage, &mask_all);
  const HomographyEstimate s = EstimateHomography(subset, prev, curr, kImage, &mask_subset);
  ASSERT_TRUE(a.success) << a.failure;
  ASSERT_TRUE(s.success) << s.failure;
  const double error_all = CornerError(a.H_curr_from_prev, TestHomography());
  const double error_subset = CornerError(s.H_curr_from_prev, TestHomography());
  EXPECT_LT(error_all, 0.05);
  EXPECT_LT(error_subset, 1.2 * error_all + 0.002);
  int differ = 0;
  for (size_t i = 0; i < mask_all.size(); ++i) differ += mask_all[i] != mask_subset[i];
  EXPECT_LE(differ, 8);  // residuals within a hair of the 1 px threshold
}
TEST(HomographyEstimatorTest, DeterministicForASeed) {
  RegistrationOptions options;
  options.method = HomographyMethod::kMagsac;
  std::vector<cv::Point2f> prev, curr;
  MakeCorrespondences(TestHomography(), 1000, 300, 0.2, 3, &prev, &curr);
  const HomographyEstimate a = EstimateHomography(options, prev, curr, kImage, nullptr);
  const HomographyEstimate b = EstimateHomography(options, prev, curr, kImage, nullptr);
  ASSERT_TRUE(a.success) << a.failure;
  EXPECT_LT(CornerError(a.H_curr_from_prev, TestHomography()), 0.1);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(a.H_curr_from_prev.val[i], b.H_curr_from_prev.val[i]);
}

void ExpectCleanFailure(const HomographyEstimate& est) {
  EXPECT_FALSE(est.success);
  EXPECT_FALSE(est.failure.empty());
  for (int i = 0; i < 9; ++i) EXPECT_EQ(est.H_curr_from_prev.val[i], Homography::eye().val[i]);
}

TEST(HomographyEstimatorTest, TooFewCorrespondences) {
  RegistrationOptions options;
  std::vector<cv::Point2f> prev, curr;
  MakeCorrespondences(TestHomography(), 10, 0, 0.0, 4, &prev, &curr);
  std::vector<uchar> mask;
  ExpectCleanFailure(EstimateHomography(options, prev, curr, kImage, &mask));
  EXPECT_EQ(mask.size(), 10u);
  ExpectCleanFailure(EstimateHomography(options, {}, {}, kImage, &mask));
}

TEST(HomographyEstimatorTest, DegenerateConfigurations) {
  RegistrationOptions options;
  std::vector<cv::Point2f> prev, curr;
  // All points on one line.
  for (int i = 0; i < 200; ++i) {
    prev.emplace_back(5.f * i, 2.f * i + 7.f);
    curr.emplace_back(5.f * i + 1.f, 2.f * i + 7.5f);
  }
  ExpectCleanFailure(EstimateHomography(options, prev, curr, kImage, nullptr));
  // All points in a tiny patch.
  prev.clear();
  curr.clear();
  cv::RNG rng(5);
  for (int i = 0; i < 200; ++i) {
    const cv::Point2f p(rng.uniform(600.f, 620.f), rng.uniform(300.f, 320.f));
    prev.push_back(p);
    curr.push_back(p + cv::Point2f(1.f, 0.f));
  }
  ExpectCleanFailure(EstimateHomography(options, prev, curr, kImage, nullptr));
  // Pure noise: no consistent motion.
  prev.clear();
  curr.clear();
  for (int i = 0; i < 500; ++i) {
    prev.emplace_back(rng.uniform(0.f, 1280.f), rng.uniform(0.f, 720.f));
    curr.emplace_back(rng.uniform(0.f, 1280.f), rng.uniform(0.f, 720.f));
  }
  ExpectCleanFailure(EstimateHomography(options, prev, curr, kImage, nullptr));
}

TEST(HomographyEstimatorTest, ImplausibleTransformsAreRejected) {
  RegistrationOptions options;
  std::string why;
  const Homography zoom(2, 0, 0, 0, 2, 0, 0, 0, 1);
  EXPECT_FALSE(IsPlausibleHomography(options, zoom, kImage, &why));
  EXPECT_NE(why.find("scale"), std::string::npos);
  const Homography stretch(1.15, 0, 0, 0, 1.0, 0, 0, 0, 1);  // s1/s2 - 1 = 0.15
  EXPECT_FALSE(IsPlausibleHomography(options, stretch, kImage, &why));
  EXPECT_NE(why.find("anisotropy"), std::string::npos);
  const Homography tilt(1, 0, 0, 0, 1, 0, 2e-4, 0, 1);  // 2e-4 * 1280 = 0.256
  EXPECT_FALSE(IsPlausibleHomography(options, tilt, kImage, &why));
  EXPECT_NE(why.find("perspective"), std::string::npos);
  const Homography flip(-1, 0, 1280, 0, 1, 0, 0, 0, 1);
  EXPECT_FALSE(IsPlausibleHomography(options, flip, kImage, &why));
  const Homography nan(std::nan(""), 0, 0, 0, 1, 0, 0, 0, 1);
  EXPECT_FALSE(IsPlausibleHomography(options, nan, kImage, &why));
  // A 30 degree rotation with a 5 % zoom and a shift is a plausible step.
  const double c = std::cos(0.5236) * 1.05, s = std::sin(0.5236) * 1.05;
  EXPECT_TRUE(
      IsPlausibleHomography(options, Homography(c, -s, 40, s, c, -30, 0, 0, 1), kImage, &why))
      << why;
  // Scaled representation of the same homography.
  EXPECT_TRUE(IsPlausibleHomography(
      options, Homography(-2 * c, 2 * s, -80, -2 * s, -2 * c, 60, 0, 0, -2), kImage, &why))
      << why;
}

}  // namespace
}  // namespace aerostack
