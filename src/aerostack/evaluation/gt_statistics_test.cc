#include "aerostack/evaluation/gt_statistics.h"

#include <gtest/gtest.h>

namespace aerostack {
namespace {

TEST(GroundTruthStatisticsTest, CountsIdsBoxesAndFrames) {
  GroundTruth gt;
  // Frames 3..7 (frame 5 without boxes); ids 1, 2 vehicles; id 7 a DCO.
  for (int f : {3, 4, 6, 7}) gt.objects.push_back({.frame = f, .id = 1, .box = {0, 0, 5, 5}});
  for (int f : {3, 4}) gt.objects.push_back({.frame = f, .id = 2, .box = {9, 0, 5, 5}});
  gt.objects.push_back({.frame = 7,
                        .id = 7,
                        .box = {0, 9, 2, 4},
                        .consider = false,
                        .object_class = ObjectClass::kPedestrian});
  const GroundTruthStatistics s = ComputeGroundTruthStatistics(gt, 25.0);
  EXPECT_EQ(s.first_frame, 3);
  EXPECT_EQ(s.last_frame, 7);
  EXPECT_EQ(s.frames, 5);
  EXPECT_EQ(s.annotated_frames, 4);
  EXPECT_DOUBLE_EQ(s.duration_s, 0.2);
  EXPECT_EQ(s.objects, 3);
  EXPECT_EQ(s.boxes, 7);
  EXPECT_EQ(s.vehicle_objects, 2);
  EXPECT_EQ(s.vehicle_boxes, 6);
  EXPECT_EQ(s.dnc_objects, 1);
  EXPECT_EQ(s.dnc_boxes, 1);
  EXPECT_EQ(s.boxes_per_class.at(ObjectClass::kCar), 6);
  EXPECT_NE(FormatStatistics("x", s).find("Moving vehicles"), std::string::npos);
}

TEST(GroundTruthStatisticsTest, EmptyGroundTruth) {
  const GroundTruthStatistics s = ComputeGroundTruthStatistics({}, 30.0);
  EXPECT_EQ(s.frames, 0);
  EXPECT_EQ(s.objects, 0);
  EXPECT_EQ(s.duration_s, 0.0);
}

}  // namespace
}  // namespace aerostack
