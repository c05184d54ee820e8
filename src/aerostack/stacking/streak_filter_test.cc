#include "aerostack/stacking/streak_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

namespace aerostack {
namespace {

// Oracle: per pixel, sort the valid pixels of its column window.
cv::Mat BruteForce(const cv::Mat& image, const cv::Mat& valid, int radius) {
  cv::Mat out(image.size(), CV_8UC1, cv::Scalar(127));
  std::vector<int> window;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      if (!valid.empty() && valid.at<uint8_t>(y, x) == 0) continue;
      window.clear();
      for (int yy = std::max(0, y - radius); yy <= std::min(image.rows - 1, y + radius); ++yy)
        if (valid.empty() || valid.at<uint8_t>(yy, x) != 0)
          window.push_back(image.at<uint8_t>(yy, x));
      std::sort(window.begin(), window.end());
      const int median = window[(window.size() - 1) / 2];
      out.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(127 + image.at<uint8_t>(y, x) - median);
    }
  return out;
}

TEST(StreakFilterTest, MatchesTheSortedWindowOnRandomImagesAndMasks) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 90), cols = 1 + static_cast<int>(rng() % 12);
    const int radius = static_cast<int>(rng() % 40);
    cv::Mat image(rows, cols, CV_8UC1), valid;
    // Uniform bytes, a few levels only (ties), or the extremes.
    const int kind = trial % 3;
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x) {
        const unsigned r = rng();
        image.at<uint8_t>(y, x) = kind == 0   ? static_cast<uint8_t>(r % 256)
                                  : kind == 1 ? static_cast<uint8_t>(100 + r % 3)
                                              : static_cast<uint8_t>(r % 2 ? 255 : 0);
      }
    if (trial % 2 == 1) {
      valid.create(rows, cols, CV_8UC1);
      for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x) valid.at<uint8_t>(y, x) = rng() % 4 ? 255 : 0;
    }
    cv::Mat got;
    RemoveStreaks(image, valid, radius, &got);
    const cv::Mat want = BruteForce(image, valid, radius);
    ASSERT_EQ(cv::countNonZero(got != want), 0)
        << "trial " << trial << " " << rows << "x" << cols << " radius " << radius;
    // A region of it: the same pixels as the whole image's result.
    const int y0 = static_cast<int>(rng() % rows), x0 = static_cast<int>(rng() % cols);
    const cv::Rect region(x0, y0, 1 + static_cast<int>(rng() % (cols - x0)),
                          1 + static_cast<int>(rng() % (rows - y0)));
    cv::Mat part;
    RemoveStreaks(image, valid, radius, region, &part);
    ASSERT_EQ(part.size(), region.size());
    ASSERT_EQ(cv::countNonZero(part != want(region)), 0)
        << "trial " << trial << " region " << region;
  }
}

// An upright stack: a bright line along the motion and a stripe of smeared
// dashes stay constant down their columns, the vehicle is 15 px long. The
// filter leaves the vehicle's contrast and flattens the rest to 127.
TEST(StreakFilterTest, FlattensStreaksAlongTheMotionAndKeepsTheVehicle) {
  cv::Mat stack(300, 100, CV_8UC1, cv::Scalar(90));
  stack.colRange(20, 22).setTo(220);          // solid lane line
  stack.colRange(60, 63).setTo(130);          // smeared dashes
  stack(cv::Rect(45, 140, 7, 15)).setTo(30);  // dark car, centred
  cv::Mat flat;
  RemoveStreaks(stack, cv::Mat(), 40, &flat);
  EXPECT_EQ(cv::countNonZero(flat(cv::Rect(45, 140, 7, 15)) == 127 + 30 - 90), 7 * 15);
  cv::Mat rest = flat.clone();
  rest(cv::Rect(45, 140, 7, 15)).setTo(127);
  EXPECT_EQ(cv::countNonZero(rest != 127), 0);
}

}  // namespace
}  // namespace aerostack
