#include "aerostack/motion/motion_output.h"

#include <gtest/gtest.h>

#include "aerostack/io/homography_io.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

TEST(MotionOutputTest, HomographyLines) {
  MotionFrame f;
  f.frame_index = 0;
  EXPECT_EQ(FormatEstimatedHomographyLine(f), FormatHomographyLine(0, Homography::eye()));
  f.frame_index = 7;
  EXPECT_EQ(FormatEstimatedHomographyLine(f), "7 0 0 0 0 0 0 0 0 0\n");
  f.registered = true;
  f.H_curr_from_prev = Homography(1, 0, 2.5, 0, 1, -1, 0, 0, 1);
  EXPECT_EQ(FormatEstimatedHomographyLine(f), "7 1 0 2.5 0 1 -1 0 0 1\n");
}

TEST(MotionOutputTest, OverlayColours) {
  const cv::Mat gray(100, 100, CV_8UC1, cv::Scalar(100));
  MotionFrame f;
  f.stationary = {{10, 10}};
  MotionVector v;
  v.position = {50, 50};
  v.velocity = {1, 0};
  f.vectors = {v};
  MotionCluster c;
  c.box = Box{70, 70, 20, 10};
  f.clusters = {c};
  cv::Mat bgr;
  DrawMotionOverlay(gray, f, &bgr);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(10, 10), cv::Vec3b(0, 0, 255));    // red
  EXPECT_EQ(bgr.at<cv::Vec3b>(50, 45), cv::Vec3b(0, 255, 255));  // yellow shaft
  EXPECT_EQ(bgr.at<cv::Vec3b>(70, 80), cv::Vec3b(255, 255, 0));  // cyan top edge
  EXPECT_EQ(bgr.at<cv::Vec3b>(30, 30), cv::Vec3b(100, 100, 100));
  EXPECT_THROW(WriteMotionOverlay("/nonexistent_dir/x.png", gray, f), Error);
}

}  // namespace
}  // namespace aerostack
