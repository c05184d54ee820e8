#include "aerostack/detection/training_augmentation.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

// Every degradation off except the resampling to the source GSD.
AppearanceAugmentationOptions Quiet(double gsd) {
  AppearanceAugmentationOptions o;
  o.min_gsd_m_per_px = o.max_gsd_m_per_px = gsd;
  o.max_blur_px = 0;
  o.motion_blur_probability = 0;
  o.shadow_probability = 0;
  o.max_gamma = 1;
  o.min_contrast = o.max_contrast = 1;
  o.max_brightness = 0;
  o.max_noise = 0;
  o.min_jpeg_quality = o.max_jpeg_quality = 100;
  return o;
}

cv::Mat Checkerboard(int w, int h) {
  cv::Mat img(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at<uint8_t>(y, x) = (x + y) % 2 == 0 ? 40 : 200;
  return img;
}

double StdDev(const cv::Mat& img) {
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  return sd[0];
}

TEST(TrainingAugmentationTest, SameSeedSameBytesOtherSeedOtherImage) {
  const AppearanceAugmentationOptions o;  // the training defaults
  cv::Mat img(90, 120, CV_8UC1);
  cv::randu(img, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 2.0);
  cv::Mat a, b, c;
  DegradeTrainingImage(o, 0.3, img, 5, &a);
  DegradeTrainingImage(o, 0.3, img, 5, &b);
  DegradeTrainingImage(o, 0.3, img, 6, &c);
  ASSERT_EQ(a.size(), img.size());
  ASSERT_EQ(a.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
}

TEST(TrainingAugmentationTest, CoarserFootageLosesDetailFinerKeepsIt) {
  // A 1-px checkerboard at the model GSD (0.3 m/px). Seen by a camera at
  // 0.6 m/px each source pixel averages 2 x 2 model pixels, which hold equal
  // parts of both greys: the pattern is gone. At 0.15 m/px (finer than the
  // model) nothing is lost.
  const cv::Mat board = Checkerboard(64, 48);
  cv::Mat coarse, fine;
  DegradeTrainingImage(Quiet(0.6), 0.3, board, 1, &coarse);
  DegradeTrainingImage(Quiet(0.15), 0.3, board, 1, &fine);
  EXPECT_LT(StdDev(coarse), 3.0);
  EXPECT_NEAR(cv::mean(coarse)[0], 120.0, 2.0);
  EXPECT_GT(StdDev(fine), 0.9 * StdDev(board));
}

TEST(TrainingAugmentationTest, ShadowDarkensOneSideByItsFactor) {
  AppearanceAugmentationOptions o = Quiet(0.3);
  o.shadow_probability = 1;
  o.min_shadow_factor = 0.85;  // the factor is drawn in [min, 0.85]: exactly 0.85
  const cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(200));
  cv::Mat out;
  DegradeTrainingImage(o, 0.3, flat, 3, &out);
  int lit = 0, shaded = 0;
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      const int v = out.at<uint8_t>(y, x);
      lit += std::abs(v - 200) <= 2;
      shaded += std::abs(v - 170) <= 2;
    }
  // The line passes within 0.4 of the image size from the centre: both
  // sides hold at least a tenth of it; only the pixels along the line
  // (JPEG ringing at quality 100) are neither.
  EXPECT_GT(lit, 1000);
  EXPECT_GT(shaded, 1000);
  EXPECT_GT(lit + shaded, 9000);
}

TEST(TrainingAugmentationTest, NoiseAndCompressionLeaveTheMeanGrey) {
  AppearanceAugmentationOptions o = Quiet(0.3);
  o.max_noise = 8;
  o.min_jpeg_quality = 10;
  o.max_jpeg_quality = 30;
  const cv::Mat flat(120, 160, CV_8UC1, cv::Scalar(128));
  double noisy = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    cv::Mat out;
    DegradeTrainingImage(o, 0.3, flat, seed, &out);
    EXPECT_NEAR(cv::mean(out)[0], 128.0, 1.5) << seed;
    noisy = std::max(noisy, StdDev(out));
  }
  EXPECT_GT(noisy, 1.0);  // some seed draws visible noise
}

TEST(TrainingAugmentationTest, RejectsBadInputAndInvertedRanges) {
  AppearanceAugmentationOptions o;
  cv::Mat out;
  EXPECT_THROW(DegradeTrainingImage(o, 0.3, cv::Mat(), 1, &out), Error);
  EXPECT_THROW(DegradeTrainingImage(o, 0.3, cv::Mat(10, 10, CV_32F), 1, &out), Error);
  o.min_gsd_m_per_px = 0.6;
  o.max_gsd_m_per_px = 0.2;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace aerostack
