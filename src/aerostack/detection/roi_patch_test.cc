#include "aerostack/detection/roi_patch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "aerostack/geometry/homography.h"

namespace aerostack {
namespace {

// Sub-pixel accuracy of OpenCV's fixed-point warp (1/32 px) plus the
// centroid bias of bilinear resampling.
constexpr double kPositionTolerancePx = 0.1;

// Frame with a bright Gaussian spot centred at `spot` (continuous pixels).
cv::Mat FrameWithSpot(cv::Size size, cv::Point2d spot) {
  cv::Mat frame(size, CV_8UC1);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      const double dx = c + 0.5 - spot.x, dy = r + 0.5 - spot.y;
      frame.at<uint8_t>(r, c) =
          cv::saturate_cast<uint8_t>(20 + 200 * std::exp(-(dx * dx + dy * dy) / (2 * 1.5 * 1.5)));
    }
  }
  return frame;
}

// Intensity-weighted centroid above the background, continuous patch pixels.
cv::Point2d Centroid(const cv::Mat& patch) {
  double sw = 0, sx = 0, sy = 0;
  for (int r = 0; r < patch.rows; ++r) {
    for (int c = 0; c < patch.cols; ++c) {
      const double w = std::max(0, patch.at<uint8_t>(r, c) - 20);
      sw += w;
      sx += w * (c + 0.5);
      sy += w * (r + 0.5);
    }
  }
  return {sx / sw, sy / sw};
}

TEST(RoiPatch, ImagePointLandsWhereImageFromPatchSays) {
  const cv::Point2d spot(203.3, 148.7);
  const cv::Mat frame = FrameWithSpot({400, 300}, spot);
  for (const double angle : {0.0, 0.7, std::numbers::pi / 2, 2.9, -2.3}) {
    OrientedBox roi;
    roi.center = spot + cv::Point2d(4.2, -3.1);
    roi.length = 41.5;
    roi.width = 23.2;
    roi.angle_rad = angle;
    SearchPatch patch;
    ExtractRoiPatch(frame, roi, &patch);
    ASSERT_EQ(patch.image.cols, 24);
    ASSERT_EQ(patch.image.rows, 42);
    EXPECT_EQ(patch.source, "roi");
    const cv::Point2d mapped = Apply(patch.image_from_patch, Centroid(patch.image));
    EXPECT_NEAR(mapped.x, spot.x, kPositionTolerancePx) << "angle " << angle;
    EXPECT_NEAR(mapped.y, spot.y, kPositionTolerancePx) << "angle " << angle;
  }
}

TEST(RoiPatch, MotionDirectionPointsUp) {
  const cv::Point2d center(150.5, 120.5);
  const double angle = 0.4;
  const cv::Point2d ahead = center + 12.0 * cv::Point2d(std::cos(angle), std::sin(angle));
  const cv::Mat frame = FrameWithSpot({300, 240}, ahead);
  OrientedBox roi;
  roi.center = center;
  roi.length = 40;
  roi.width = 20;
  roi.angle_rad = angle;
  SearchPatch patch;
  ExtractRoiPatch(frame, roi, &patch);
  const cv::Point2d c = Centroid(patch.image);
  EXPECT_NEAR(c.x, 10.0, kPositionTolerancePx);
  EXPECT_NEAR(c.y, 20.0 - 12.0, kPositionTolerancePx);
}

TEST(RoiPatch, ValidMaskMatchesBruteForceAtFrameBorder) {
  cv::Mat frame(100, 120, CV_8UC1);
  cv::RNG(5).fill(frame, cv::RNG::UNIFORM, 0, 256);
  OrientedBox roi;
  roi.center = {8.0, 90.0};  // sticks out over the left and bottom borders
  roi.length = 50;
  roi.width = 24;
  roi.angle_rad = 1.1;
  SearchPatch patch;
  ExtractRoiPatch(frame, roi, &patch);
  ASSERT_EQ(patch.valid.size(), patch.image.size());
  int n_valid = 0, n_invalid = 0;
  for (int v = 0; v < patch.image.rows; ++v) {
    for (int u = 0; u < patch.image.cols; ++u) {
      // Source position in pixel-index coordinates (pixel centres at c).
      const cv::Point2d s =
          Apply(patch.image_from_patch, {u + 0.5, v + 0.5}) - cv::Point2d(0.5, 0.5);
      const double margin = std::min({s.x, s.y, frame.cols - 1 - s.x, frame.rows - 1 - s.y});
      if (std::abs(margin) < 1e-3) continue;
      const bool inside = margin > 0;
      EXPECT_EQ(patch.valid.at<uint8_t>(v, u), inside ? 255 : 0) << u << "," << v;
      if (inside) {
        ++n_valid;
      } else {
        ++n_invalid;
        EXPECT_EQ(patch.image.at<uint8_t>(v, u), 127);
      }
    }
  }
  EXPECT_GT(n_valid, 100);
  EXPECT_GT(n_invalid, 100);
}

TEST(RoiPatch, FullyInsideRoiIsAllValidAndMatchesDirectSampling) {
  cv::Mat frame(80, 90, CV_8UC1);
  cv::RNG(9).fill(frame, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(frame, frame, {0, 0}, 2.0);
  OrientedBox roi;
  roi.center = {45, 40};
  roi.length = 30;
  roi.width = 12;
  roi.angle_rad = -0.3;
  SearchPatch patch;
  ExtractRoiPatch(frame, roi, &patch);
  EXPECT_EQ(cv::countNonZero(patch.valid), static_cast<int>(patch.valid.total()));
  for (int v = 0; v < patch.image.rows; ++v) {
    for (int u = 0; u < patch.image.cols; ++u) {
      const cv::Point2d s =
          Apply(patch.image_from_patch, {u + 0.5, v + 0.5}) - cv::Point2d(0.5, 0.5);
      cv::Mat sample;
      cv::getRectSubPix(frame, {1, 1}, cv::Point2f(s), sample);
      EXPECT_NEAR(patch.image.at<uint8_t>(v, u), sample.at<uint8_t>(0, 0), 1.0);
    }
  }
}

TEST(RoiPatch, ReusesBuffersAndSetsCluster) {
  cv::Mat frame(60, 60, CV_8UC1, cv::Scalar(50));
  MotionCluster cluster;
  cluster.roi.center = {30, 30};
  cluster.roi.length = 20;
  cluster.roi.width = 10;
  SearchPatch patch;
  ExtractRoiPatch(frame, cluster, 3, &patch);
  EXPECT_EQ(patch.cluster, 3);
  const uint8_t* image_data = patch.image.data;
  const uint8_t* valid_data = patch.valid.data;
  cluster.roi.center = {20, 25};
  cluster.roi.angle_rad = 2.0;
  ExtractRoiPatch(frame, cluster, 4, &patch);
  EXPECT_EQ(patch.cluster, 4);
  EXPECT_EQ(patch.image.data, image_data);
  EXPECT_EQ(patch.valid.data, valid_data);
}

TEST(RoiPatch, MapToImageGivesHullOfRotatedBox) {
  SearchPatch patch;
  patch.image_from_patch = ImageFromUprightPatch({100, 50}, std::numbers::pi / 2, 10, 20);
  // Driving down (+y): patch up = image +y, patch +u = image -x.
  const Box b = MapToImage(patch, Box{0, 0, 10, 20});
  EXPECT_NEAR(b.x, 95, 1e-9);
  EXPECT_NEAR(b.y, 40, 1e-9);
  EXPECT_NEAR(b.w, 10, 1e-9);
  EXPECT_NEAR(b.h, 20, 1e-9);
  patch.image_from_patch = ImageFromUprightPatch({0, 0}, std::numbers::pi / 4, 10, 10);
  const Box d = MapToImage(patch, Box{0, 0, 10, 10});
  EXPECT_NEAR(d.w, 10 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(d.h, 10 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(d.center().x, 0, 1e-9);
  EXPECT_NEAR(d.center().y, 0, 1e-9);
}

TEST(RoiPatch, KeepBoxNearestMasterKeepsTheBoxAtTheMaster) {
  SearchPatch patch;
  patch.image = cv::Mat(40, 20, CV_8UC1, cv::Scalar(127));
  patch.image_from_patch = Affine2(1, 0, 100, 0, 1, 50);  // patch (0, 0) -> image (100, 50)
  const std::vector<ScoredBox> boxes = {{{2, 2, 4, 4}, 0.9}, {{5, 20, 6, 10}, 0.5},
                                        {{12, 30, 4, 4}, 0.7}};
  // Master inside the second box (image 105..111 x 70..80).
  patch.master_position = {107, 75};
  std::vector<ScoredBox> kept = boxes;
  KeepBoxNearestMaster(patch, 1.0, &kept);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].box, boxes[1].box);
  // Master 3 px right of the third box (image 112..116 x 80..84): kept within
  // a radius of 3, dropped with 2.
  patch.master_position = {119, 82};
  kept = boxes;
  KeepBoxNearestMaster(patch, 3.0, &kept);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].box, boxes[2].box);
  kept = boxes;
  KeepBoxNearestMaster(patch, 2.0, &kept);
  EXPECT_TRUE(kept.empty());
  // No master position (a ROI patch): every box stays.
  patch.master_position = {NAN, NAN};
  kept = boxes;
  KeepBoxNearestMaster(patch, 3.0, &kept);
  EXPECT_EQ(kept.size(), boxes.size());
}

}  // namespace
}  // namespace aerostack
