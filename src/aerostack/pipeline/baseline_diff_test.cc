#include "aerostack/pipeline/baseline_diff.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

// A bright 6x15 px "car" moving 5 px/frame (one car length per frame gap) to the right over a noisy,
// camera-translated background: the baseline finds it at its current
// position only (no ghost at the old ones).
TEST(BaselineDiff, FindsMovingBlobWithoutGhosts) {
  BaselineDiffOptions options;
  options.frame_gap = 3;
  BaselineDiffDetector detector(options, 0.3);
  cv::RNG rng(5);
  cv::Mat world(400, 600, CV_8UC1);
  rng.fill(world, cv::RNG::UNIFORM, 60, 90);
  cv::GaussianBlur(world, world, {0, 0}, 1.5);
  std::vector<Detection> dets;
  Box last_truth;
  for (int t = 0; t < 12; ++t) {
    const double cam = 1.5 * t;  // camera moves 1.5 px/frame: world x = image x + cam
    cv::Mat frame;
    const cv::Matx23d image_from_world(1, 0, -cam, 0, 1, 0);
    cv::warpAffine(world, frame, image_from_world, {400, 300}, cv::INTER_LINEAR);
    const double car_x = 100 + 5.0 * t;  // world coordinates
    last_truth = {car_x - cam, 150, 15, 6};
    cv::rectangle(frame, cv::Rect(cvRound(last_truth.x), 150, 15, 6), cv::Scalar(220), cv::FILLED);
    const Homography H = t == 0 ? Homography::eye() : Homography(1, 0, -1.5, 0, 1, 0, 0, 0, 1);
    detector.Process(frame, H, true, &dets);
    if (t < 6) {
      EXPECT_TRUE(dets.empty()) << "history not full at t=" << t;
    }
  }
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_GT(IoU(dets[0].box, last_truth), 0.5);
  // An unregistered frame resets the history.
  cv::Mat blank(300, 400, CV_8UC1, cv::Scalar(0));
  detector.Process(blank, Homography::eye(), false, &dets);
  EXPECT_TRUE(dets.empty());
}

TEST(BaselineDiff, RejectsInconsistentOptions) {
  BaselineDiffOptions options;
  options.min_area_m2 = 10;
  options.max_area_m2 = 5;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace aerostack
