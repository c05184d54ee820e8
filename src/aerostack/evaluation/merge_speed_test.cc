#include "aerostack/evaluation/merge_speed.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

// Vehicles of known constant image velocity, a 6x12 box each, frames 0..40.
struct Mover {
  int id;
  cv::Point2d start, velocity;
  bool consider = true;
};

GroundTruth Movers(const std::vector<Mover>& movers) {
  GroundTruth gt;
  for (int frame = 0; frame <= 40; ++frame) {
    for (const Mover& m : movers) {
      const cv::Point2d c = m.start + m.velocity * frame;
      GtObject o;
      o.frame = frame;
      o.id = m.id;
      o.box = {c.x - 3, c.y - 6, 6, 12};
      o.consider = m.consider;
      gt.objects.push_back(o);
    }
  }
  return gt;
}

// A box around the centres of the given movers at `frame`.
Detection Around(const std::vector<Mover>& movers, std::vector<int> ids, int frame) {
  Box hull{1e9, 1e9, 0, 0};
  double x1 = -1e9, y1 = -1e9;
  for (const Mover& m : movers) {
    if (std::find(ids.begin(), ids.end(), m.id) == ids.end()) continue;
    const cv::Point2d c = m.start + m.velocity * frame;
    hull.x = std::min(hull.x, c.x - 2);
    hull.y = std::min(hull.y, c.y - 2);
    x1 = std::max(x1, c.x + 2);
    y1 = std::max(y1, c.y + 2);
  }
  Detection d;
  d.box = {hull.x, hull.y, x1 - hull.x, y1 - hull.y};
  return d;
}

const std::vector<Mover> kMovers = {
    {1, {100, 100}, {1.0, 0}},        {2, {100, 108}, {1.3, 0}},    // 0.3 px/frame apart
    {3, {300, 100}, {1.0, 0}},        {4, {300, 108}, {1.05, 0}},   // 0.05
    {5, {500, 100}, {1.0, 0}},        {6, {500, 108}, {1.6, 0.8}},  // 1.0
    {7, {100, 116}, {1.0, 0}, false},                               // do-not-care beside 1
};

TEST(MergeSpeedTest, BinsEachMergedBoxByItsVehiclesRelativeVelocity) {
  std::vector<FrameDetections> det(2);
  det[0].frame = 20;
  det[0].detections = {Around(kMovers, {1, 2}, 20), Around(kMovers, {3, 4}, 20),
                       Around(kMovers, {5, 6}, 20), Around(kMovers, {1}, 20),
                       Around(kMovers, {1, 7}, 20)};  // one vehicle and a DCO: not merged
  det[1].frame = 5;  // 10 frames back is before the first box: unknown
  det[1].detections = {Around(kMovers, {1, 2}, 5)};
  const MergeSpeedBins bins = BinMergedBySpeed({}, Movers(kMovers), det, {0.2, 0.4}, 10);
  EXPECT_EQ(bins.counts, (std::vector<long long>{1, 1, 1}));
  EXPECT_EQ(bins.unknown, 1);
  EXPECT_EQ(bins.total(), 4);
  EXPECT_EQ(FormatMergeSpeedBins(bins, 10),
            "merged detections by relative speed (px/frame, +-10 frames): <0.2 1, 0.2-0.4 1, "
            ">=0.4 1, unknown 1");
  // The window decides what is known: +-3 frames reach frame 2.
  EXPECT_EQ(BinMergedBySpeed({}, Movers(kMovers), det, {0.2, 0.4}, 3).unknown, 0);
  // No edges: one bin.
  EXPECT_EQ(BinMergedBySpeed({}, Movers(kMovers), det, {}, 10).counts, (std::vector<long long>{3}));
  // The evaluated frame range applies.
  EvaluationOptions late;
  late.first_frame = 21;
  EXPECT_EQ(BinMergedBySpeed(late, Movers(kMovers), det, {0.2, 0.4}, 10).total(), 0);
}

TEST(MergeSpeedTest, AThreeVehicleBoxTakesTheLargestPairwiseSpeed) {
  std::vector<FrameDetections> det(1);
  det[0].frame = 20;
  det[0].detections = {Around(kMovers, {1, 2, 7}, 20)};
  // 7 is a DCO: only 1 and 2 count (0.3).
  EXPECT_EQ(BinMergedBySpeed({}, Movers(kMovers), det, {0.2, 0.4}, 10).counts,
            (std::vector<long long>{0, 1, 0}));
  // 7 counted and slower: it lags 1 by 0.5 and 2 by 0.8 px/frame, so 0.8.
  std::vector<Mover> movers = kMovers;
  movers[6].consider = true;
  movers[6].velocity = {0.5, 0};
  det[0].detections = {Around(movers, {1, 2, 7}, 20)};
  EXPECT_EQ(BinMergedBySpeed({}, Movers(movers), det, {0.2, 0.4, 0.7}, 10).counts,
            (std::vector<long long>{0, 0, 0, 1}));
}

TEST(MergeSpeedTest, BadEdgesOrWindowAreRejected) {
  const GroundTruth gt = Movers(kMovers);
  EXPECT_THROW(BinMergedBySpeed({}, gt, {}, {0.4, 0.2}, 10), Error);
  EXPECT_THROW(BinMergedBySpeed({}, gt, {}, {0.0}, 10), Error);
  EXPECT_THROW(BinMergedBySpeed({}, gt, {}, {0.2}, 0), Error);
}

}  // namespace
}  // namespace aerostack
