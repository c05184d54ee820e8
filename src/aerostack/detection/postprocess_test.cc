#include "aerostack/detection/postprocess.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tuple>
#include <vector>

#include "aerostack/geometry/homography.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {
namespace {

Detection Make(Box box, double score = 1.0, std::string source = "roi") {
  Detection d;
  d.box = box;
  d.score = score;
  d.method = "segmentation";
  d.source = std::move(source);
  return d;
}

TEST(FuseDuplicates, AveragesOverlappingBoxesAndKeepsOthers) {
  PostprocessOptions o;
  // IoU(a, b) = 9*19 / (2*200 - 171) = 0.747 > 0.5; c is far away.
  std::vector<Detection> dets = {Make({0, 0, 10, 20}), Make({30, 0, 10, 20}),
                                 Make({1, 1, 10, 20}, 1.0, "stack")};
  FuseDuplicates(o, &dets);
  ASSERT_EQ(dets.size(), 2u);
  EXPECT_EQ(dets[0].box, (Box{0.5, 0.5, 10, 20}));
  EXPECT_EQ(dets[0].source, "roi");  // the seed (top-left first on ties)
  EXPECT_EQ(dets[1].box, (Box{30, 0, 10, 20}));
}

TEST(FuseDuplicates, ThresholdIsStrict) {
  PostprocessOptions o;
  // IoU = 100 / 200 = 0.5 exactly: not above fuse_iou.
  std::vector<Detection> dets = {Make({0, 0, 10, 20}), Make({0, 0, 10, 10})};
  FuseDuplicates(o, &dets);
  EXPECT_EQ(dets.size(), 2u);
  o.fuse_iou = 0.49;
  FuseDuplicates(o, &dets);
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_EQ(dets[0].box, (Box{0, 0, 10, 15}));
}

// Two boxes both from stacks fuse above fuse_iou_stacked; a pair with a
// motion-ROI box needs fuse_iou.
TEST(FuseDuplicates, StackedPairsUseTheirOwnThreshold) {
  PostprocessOptions o;
  o.fuse_iou = 0.5;
  o.fuse_iou_stacked = 0.2;
  // IoU = 100 / 300 = 0.333.
  const Box a{0, 0, 10, 20}, b{0, 10, 10, 20};
  for (const auto& [first, second, fused] :
       {std::tuple{"stack", "stack", true}, std::tuple{"stack", "roi", false},
        std::tuple{"roi", "roi", false}}) {
    std::vector<Detection> dets = {Make(a, 1.0, first), Make(b, 1.0, second)};
    FuseDuplicates(o, &dets);
    EXPECT_EQ(dets.size(), fused ? 1u : 2u) << first << " + " << second;
  }
}

TEST(FuseDuplicates, GreedySeedDoesNotChain) {
  PostprocessOptions o;
  // a-b IoU = 16/24 = 0.667, b-c IoU = 0.667, a-c IoU = 12/28 = 0.43.
  // The seed a (highest score) takes b; c stays on its own.
  std::vector<Detection> dets = {Make({2, 0, 10, 2}, 0.5), Make({0, 0, 10, 2}, 0.9),
                                 Make({4, 0, 10, 2}, 0.7)};
  FuseDuplicates(o, &dets);
  ASSERT_EQ(dets.size(), 2u);
  EXPECT_EQ(dets[0].box, (Box{1, 0, 10, 2}));
  EXPECT_EQ(dets[0].score, 0.9);
  EXPECT_EQ(dets[1].box, (Box{4, 0, 10, 2}));
  EXPECT_EQ(dets[1].score, 0.7);
}

TEST(FuseDuplicates, ResultDoesNotDependOnInputOrder) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(0, 60), size(8, 25);
  std::vector<Detection> dets;
  for (int i = 0; i < 40; ++i) dets.push_back(Make({pos(rng), pos(rng), size(rng), size(rng)}));
  PostprocessOptions o;
  std::vector<Detection> a = dets;
  FuseDuplicates(o, &a);
  std::shuffle(dets.begin(), dets.end(), rng);
  FuseDuplicates(o, &dets);
  ASSERT_EQ(a.size(), dets.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].box, dets[i].box);
  EXPECT_LT(a.size(), 40u);
}

TEST(SuppressNonMaxima, MatchesGreedyCharacterisationOnRandomBoxes) {
  // Greedy NMS is the unique subset in which a box is kept iff no kept box of
  // higher score overlaps it by more than nms_iou.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(0, 100), size(5, 30), score(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Detection> dets;
    for (int i = 0; i < 60; ++i) {
      dets.push_back(Make({pos(rng), pos(rng), size(rng), size(rng)}, score(rng)));
    }
    PostprocessOptions o;
    o.nms_iou = trial % 2 ? 0.3 : 0.6;
    std::vector<Detection> kept = dets;
    SuppressNonMaxima(o, &kept);
    ASSERT_FALSE(kept.empty());
    for (size_t i = 1; i < kept.size(); ++i) EXPECT_GE(kept[i - 1].score, kept[i].score);
    for (const Detection& d : dets) {
      bool overlapped_by_higher_kept = false;
      for (const Detection& k : kept) {
        if (k.score > d.score && IoU(k.box, d.box) > o.nms_iou) overlapped_by_higher_kept = true;
      }
      const bool is_kept = std::any_of(kept.begin(), kept.end(), [&](const Detection& k) {
        return k.box == d.box && k.score == d.score;
      });
      EXPECT_EQ(is_kept, !overlapped_by_higher_kept) << "trial " << trial;
    }
  }
}

TEST(SuppressNonMaxima, HandComputedCase) {
  PostprocessOptions o;
  // b overlaps a with IoU 16/24 = 0.667 and has the lower score; c overlaps
  // a with IoU 4/36 = 0.11.
  std::vector<Detection> dets = {Make({2, 0, 10, 2}, 0.4), Make({0, 0, 10, 2}, 0.8),
                                 Make({8, 0, 10, 2}, 0.6)};
  SuppressNonMaxima(o, &dets);
  ASSERT_EQ(dets.size(), 2u);
  EXPECT_EQ(dets[0].box, (Box{0, 0, 10, 2}));
  EXPECT_EQ(dets[1].box, (Box{8, 0, 10, 2}));
}

TEST(RemoveOutliers, CountsPositionsInsideHalfOpenBoxes) {
  PostprocessOptions o;
  std::vector<Detection> dets = {Make({0, 0, 10, 10}), Make({20, 0, 10, 10})};
  // Box 1: (0,0), (9.9,9.9), (5,5), (1,2) inside; (10,5) on the open edge.
  // Box 2: three inside only.
  const std::vector<cv::Point2d> positions = {{0, 0},  {9.9, 9.9}, {5, 5},  {1, 2},   {10, 5},
                                              {21, 1}, {25, 5},    {29, 9}, {30, 10}, {-1, 3}};
  std::vector<Detection> a = dets;
  RemoveOutliers(o, positions, &a);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].box, (Box{0, 0, 10, 10}));
  o.min_motion_vectors = 3;
  a = dets;
  RemoveOutliers(o, positions, &a);
  EXPECT_EQ(a.size(), 2u);
  o.min_motion_vectors = 5;
  a = dets;
  RemoveOutliers(o, positions, &a);
  EXPECT_TRUE(a.empty());
  o.min_motion_vectors = 0;
  a = dets;
  RemoveOutliers(o, {}, &a);
  EXPECT_EQ(a.size(), 2u);
}

TEST(Postprocess, PicksTheCombinationForTheMethod) {
  PostprocessOptions o;
  // Two overlapping boxes (IoU 0.667) with 4 vectors inside their union, and
  // a box without vectors.
  const std::vector<Detection> dets = {Make({0, 0, 10, 2}, 0.9), Make({2, 0, 10, 2}, 0.5),
                                       Make({50, 50, 10, 10}, 0.7)};
  const std::vector<cv::Point2d> positions = {{3, 1}, {4, 1}, {5, 1}, {6, 1}};
  std::vector<Detection> seg = dets;
  Postprocess(o, "segmentation", positions, &seg);
  ASSERT_EQ(seg.size(), 1u);
  EXPECT_EQ(seg[0].box, (Box{1, 0, 10, 2}));  // fused mean
  std::vector<Detection> det = dets;
  Postprocess(o, "detector", positions, &det);
  ASSERT_EQ(det.size(), 1u);
  EXPECT_EQ(det[0].box, (Box{0, 0, 10, 2}));  // the higher-scoring box
  std::vector<Detection> other = dets;
  EXPECT_THROW(Postprocess(o, "baseline", positions, &other), Error);
}

// Boxes are cut to the frame; a vehicle more than half out of view (its
// box, from a detector window or a stack, reaching past the border) is
// dropped, one at least half in view is kept with its cut box. Hand-computed
// areas in a 100 x 50 frame.
TEST(KeepInView, DropsVehiclesMostlyOutOfTheFrame) {
  PostprocessOptions o;
  const Box frame{0, 0, 100, 50};
  std::vector<Detection> dets = {
      Make({10, 10, 20, 10}, 1.0, "a"),   // inside: kept as is
      Make({-10, 10, 20, 10}, 1.0, "b"),  // half in view (100 of 200): kept, cut
      Make({-12, 10, 20, 10}, 1.0, "c"),  // 8 of 20 columns in view: dropped
      Make({90, 45, 20, 10}, 1.0, "d"),   // a quarter in view at a corner: dropped
      Make({95, 40, 4, 10}, 1.0, "e"),    // inside, touching the border: kept
      Make({120, 10, 20, 10}, 1.0, "f"),  // wholly outside: dropped
  };
  KeepInView(o, frame, &dets);
  ASSERT_EQ(dets.size(), 3u);
  EXPECT_EQ(dets[0].source, "a");
  EXPECT_EQ(dets[0].box, (Box{10, 10, 20, 10}));
  EXPECT_EQ(dets[1].source, "b");
  EXPECT_EQ(dets[1].box, (Box{0, 10, 10, 10}));
  EXPECT_EQ(dets[2].source, "e");
  // 0 keeps every box with some area in the frame, cut.
  o.min_in_view_fraction = 0;
  std::vector<Detection> all = {Make({-12, 10, 20, 10}), Make({120, 10, 20, 10})};
  KeepInView(o, frame, &all);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].box, (Box{0, 10, 8, 10}));
}

TEST(ToImageDetections, MapsHullAndCopiesPatchMetadata) {
  SearchPatch patch;
  patch.image_from_patch = ImageFromUprightPatch({100, 200}, 0.0, 20, 40);  // driving right
  patch.source = "stack";
  patch.stack_id = 7;
  std::vector<Detection> dets;
  ToImageDetections(patch, {ScoredBox{{5, 10, 10, 20}, 0.8}}, "detector", &dets);
  ASSERT_EQ(dets.size(), 1u);
  // Upright patch rotated so that up = +x: the patch centre box maps to a
  // 20 x 10 box centred on (100, 200).
  EXPECT_NEAR(dets[0].box.x, 90, 1e-9);
  EXPECT_NEAR(dets[0].box.y, 195, 1e-9);
  EXPECT_NEAR(dets[0].box.w, 20, 1e-9);
  EXPECT_NEAR(dets[0].box.h, 10, 1e-9);
  EXPECT_EQ(dets[0].score, 0.8);
  EXPECT_EQ(dets[0].method, "detector");
  EXPECT_EQ(dets[0].source, "stack");
  EXPECT_EQ(dets[0].stack_id, 7);
}

TEST(PostprocessOptions, RejectsAbsurdValues) {
  PostprocessOptions o;
  EXPECT_NO_THROW(o.Check());
  OptionSet set(PostprocessOptions::kSection);
  o.DescribeFields(&set);
  EXPECT_THROW(set.SetFromText("fuse_iou", "1.5"), Error);
  EXPECT_THROW(set.SetFromText("min_motion_vectors", "-1"), Error);
  o.nms_iou = -0.1;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace aerostack
