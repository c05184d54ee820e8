// Hand-computed small cases for the per-frame matching and the metrics.
#include "aerostack/evaluation/metrics.h"

#include <gtest/gtest.h>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {
namespace {

GtObject Vehicle(Box b) { return GtObject{.box = b}; }
GtObject Bicycle(Box b) {
  return GtObject{.box = b, .consider = false, .object_class = ObjectClass::kBicycle};
}
// Boxes of height 10 on one row: IoU is the 1-D interval overlap ratio.
Box Span(double x0, double x1) { return {x0, 0, x1 - x0, 10}; }

constexpr double kEps = 1e-12;

TEST(MatchFrameTest, EmptyFrame) {
  const FrameMatch m = MatchFrame({}, 3, {}, {});
  EXPECT_EQ(m.frame, 3);
  EXPECT_EQ(m.tp() + m.fp() + m.fn(), 0);
  EXPECT_EQ(m.modp(), 0.0);
}

TEST(MatchFrameTest, GtWithoutDetectionsAreMissesAndDetectionsAloneAreFalsePositives) {
  const FrameMatch misses = MatchFrame({}, 0, {Vehicle(Span(0, 10)), Vehicle(Span(50, 60))}, {});
  EXPECT_EQ(misses.fn(), 2);
  EXPECT_EQ(misses.num_gt, 2);
  const FrameMatch fps = MatchFrame({}, 0, {}, {Span(0, 10), Span(50, 60), Span(80, 90)});
  EXPECT_EQ(fps.fp(), 3);
}

TEST(MatchFrameTest, DetectionMatchesTheBetterOfTwoGtBoxes) {
  // GT A = [0,10], B = [5,15]; detection [1,11]: IoU(A) = 9/11, IoU(B) = 6/14.
  const FrameMatch m =
      MatchFrame({}, 0, {Vehicle(Span(0, 10)), Vehicle(Span(5, 15))}, {Span(1, 11)});
  ASSERT_EQ(m.tp(), 1);
  EXPECT_EQ(m.matches[0].gt, 0);
  EXPECT_EQ(m.matches[0].det, 0);
  EXPECT_NEAR(m.matches[0].iou, 9.0 / 11.0, kEps);
  ASSERT_EQ(m.fn(), 1);
  EXPECT_EQ(m.missed_gt[0], 1);
  EXPECT_EQ(m.fp(), 0);
  EXPECT_NEAR(m.modp(), 9.0 / 11.0, kEps);
}

TEST(MatchFrameTest, MaximisesTotalIouNotGreedy) {
  // A = [0,10], B = [6,16]; d1 = [1,11], d2 = [-2,8].
  // IoU: A-d1 9/11, A-d2 8/12, B-d1 5/15, B-d2 2/18.
  // Greedy (A-d1 first) gives 9/11 + 2/18 = 0.929; optimum A-d2 + B-d1 = 1.
  const FrameMatch m =
      MatchFrame({}, 0, {Vehicle(Span(0, 10)), Vehicle(Span(6, 16))}, {Span(1, 11), Span(-2, 8)});
  ASSERT_EQ(m.tp(), 2);
  EXPECT_EQ(m.matches[0].gt, 0);
  EXPECT_EQ(m.matches[0].det, 1);
  EXPECT_EQ(m.matches[1].gt, 1);
  EXPECT_EQ(m.matches[1].det, 0);
  EXPECT_NEAR(m.iou_sum(), 1.0, kEps);
  EXPECT_NEAR(m.modp(), 0.5, kEps);
}

TEST(MatchFrameTest, MaximalTotalIouMayMapFewerPairs) {
  // A = [0,10], B = [8,18]; d1 = [2,12], d2 = [-5,5].
  // IoU: A-d1 8/12, A-d2 5/15, B-d1 4/16, B-d2 0. {A-d1} = 0.667 beats
  // {A-d2, B-d1} = 0.583: the total-IoU criterion of METHOD.md 1.2 maps one
  // pair, leaving B missed and d2 a false positive.
  const FrameMatch m =
      MatchFrame({}, 0, {Vehicle(Span(0, 10)), Vehicle(Span(8, 18))}, {Span(2, 12), Span(-5, 5)});
  ASSERT_EQ(m.tp(), 1);
  EXPECT_EQ(m.matches[0].gt, 0);
  EXPECT_EQ(m.matches[0].det, 0);
  EXPECT_EQ(m.fn(), 1);
  EXPECT_EQ(m.fp(), 1);
}

TEST(MatchFrameTest, TiesStillGiveOneToOneMatching) {
  // Detection [5,25] overlaps A = [0,10] and B = [20,30] by 5 each:
  // IoU 50 / 250 = 0.2 with both. Exactly one is mapped.
  const FrameMatch m =
      MatchFrame({}, 0, {Vehicle(Span(0, 10)), Vehicle(Span(20, 30))}, {Span(5, 25)});
  EXPECT_EQ(m.tp(), 1);
  EXPECT_EQ(m.fn(), 1);
  EXPECT_EQ(m.fp(), 0);
  EXPECT_NEAR(m.modp(), 0.2, kEps);
  // Two identical GT boxes and two identical detections: both mapped.
  const FrameMatch twins =
      MatchFrame({}, 0, {Vehicle(Span(0, 10)), Vehicle(Span(0, 10))}, {Span(1, 11), Span(1, 11)});
  EXPECT_EQ(twins.tp(), 2);
  EXPECT_EQ(twins.fp() + twins.fn(), 0);
}

TEST(MatchFrameTest, IouExactlyAtThresholdCounts) {
  // GT 10x10, detection 10x1 inside it: IoU = 10/100 = 0.1 exactly.
  const FrameMatch at = MatchFrame({}, 0, {Vehicle({0, 0, 10, 10})}, {{0, 0, 10, 1}});
  EXPECT_EQ(at.tp(), 1);
  EXPECT_DOUBLE_EQ(at.matches[0].iou, 0.1);
  // 10x0.99: IoU = 0.099 < 0.1.
  const FrameMatch below = MatchFrame({}, 0, {Vehicle({0, 0, 10, 10})}, {{0, 0, 10, 0.99}});
  EXPECT_EQ(below.tp(), 0);
  EXPECT_EQ(below.fp(), 1);
  EXPECT_EQ(below.fn(), 1);
  // A stricter threshold turns the 0.1 pair into FP + FN.
  EvaluationOptions strict;
  strict.iou_threshold = 0.5;
  const FrameMatch s = MatchFrame(strict, 0, {Vehicle({0, 0, 10, 10})}, {{0, 0, 10, 1}});
  EXPECT_EQ(s.tp(), 0);
  EXPECT_EQ(s.fp(), 1);
}

TEST(MatchFrameTest, DoNotCareObjectsAreNeitherObjectsNorMisses) {
  const FrameMatch m = MatchFrame({}, 0, {Bicycle(Span(0, 10))}, {});
  EXPECT_EQ(m.num_gt, 0);
  EXPECT_EQ(m.num_dco, 1);
  EXPECT_EQ(m.fn(), 0);
}

TEST(MatchFrameTest, DoNotCareOverlapModes) {
  // DCO [0,10]. Detections: [5,15] (IoU 1/3), [9,19] (IoU 1/19 ~ 0.053),
  // [10,20] (touching: zero area), [40,50] (far).
  const std::vector<GtObject> gt = {Bicycle(Span(0, 10))};
  const std::vector<Box> det = {Span(5, 15), Span(9, 19), Span(10, 20), Span(40, 50)};
  const FrameMatch kernel = MatchFrame({}, 0, gt, det);
  EXPECT_EQ(kernel.excused, (std::vector<int>{0}));
  EXPECT_EQ(kernel.false_positives, (std::vector<int>{1, 2, 3}));
  EvaluationOptions any;
  any.dnc_overlap = DncOverlap::kAny;
  const FrameMatch loose = MatchFrame(any, 0, gt, det);
  EXPECT_EQ(loose.excused, (std::vector<int>{0, 1}));
  EXPECT_EQ(loose.false_positives, (std::vector<int>{2, 3}));
}

TEST(MatchFrameTest, VehicleBeatsDoNotCareForTheSameDetection) {
  // The mapping is computed against non-DCO GT first, so a detection over a
  // vehicle and a bicycle is a TP for the vehicle.
  const FrameMatch m =
      MatchFrame({}, 0, {Bicycle(Span(0, 10)), Vehicle(Span(2, 12))}, {Span(1, 11)});
  ASSERT_EQ(m.tp(), 1);
  EXPECT_EQ(m.matches[0].gt, 1);
  EXPECT_TRUE(m.excused.empty());
  // A second detection on the bicycle only is excused, not an FP.
  const FrameMatch two =
      MatchFrame({}, 0, {Bicycle(Span(0, 10)), Vehicle(Span(30, 40))}, {Span(30, 40), Span(0, 10)});
  EXPECT_EQ(two.tp(), 1);
  EXPECT_EQ(two.excused, (std::vector<int>{1}));
  EXPECT_EQ(two.fp(), 0);
}

TEST(MergedDetectionTest, OneBoxOverTwoVehiclesIsMergedAndCostsARecall) {
  // Overtaking: A = (0,0,20,10), centre (10,5); B = (0,12,20,10), centre
  // (10,17). D0 = (0,0,20,22) holds both centres; IoU(D0, A) = 200/440, so
  // D0 maps to one vehicle and the other is missed. D1 = (40,0,20,10) is
  // over nothing: an FP, not merged.
  const FrameMatch m = MatchFrame({}, 0, {Vehicle({0, 0, 20, 10}), Vehicle({0, 12, 20, 10})},
                                  {{0, 0, 20, 22}, {40, 0, 20, 10}});
  EXPECT_EQ(m.merged, (std::vector<int>{0}));
  EXPECT_EQ(m.tp(), 1);
  EXPECT_EQ(m.fn(), 1);
  EXPECT_EQ(m.false_positives, (std::vector<int>{1}));
  // Each vehicle in its own box: nothing merged.
  const FrameMatch split = MatchFrame({}, 0, {Vehicle({0, 0, 20, 10}), Vehicle({0, 12, 20, 10})},
                                      {{0, 0, 20, 10}, {0, 12, 20, 10}});
  EXPECT_TRUE(split.merged.empty());
  EXPECT_EQ(split.tp(), 2);
}

TEST(MergedDetectionTest, CentreTestIsHalfOpen) {
  // A = [0,20] (centre x 10), B = [20,40] (centre x 30), both centre y 5.
  const std::vector<GtObject> gt = {Vehicle(Span(0, 20)), Vehicle(Span(20, 40))};
  // [5,30) stops at B's centre: holds one centre. [5,30.5) holds both, and so
  // does [10,31) (starts on A's centre, which is inside).
  const FrameMatch m = MatchFrame({}, 0, gt, {Span(5, 30), Span(5, 30.5), Span(10, 31)});
  EXPECT_EQ(m.merged, (std::vector<int>{1, 2}));
}

TEST(MergedDetectionTest, DoNotCareCentresDoNotCountAndEachBoxCountsOnce) {
  // A vehicle and a bicycle under one box: one non-DCO centre, not merged.
  const FrameMatch dco =
      MatchFrame({}, 0, {Vehicle(Span(0, 20)), Bicycle(Span(20, 40))}, {Span(0, 40)});
  EXPECT_TRUE(dco.merged.empty());
  // Three vehicles under one box: one merged detection, not two. A second box
  // over the first two is merged too (unmapped, so an FP; merging does not
  // depend on the matching).
  const FrameMatch three =
      MatchFrame({}, 0, {Vehicle(Span(0, 10)), Vehicle(Span(10, 20)), Vehicle(Span(20, 30))},
                 {Span(0, 30), Span(0, 20)});
  EXPECT_EQ(three.merged, (std::vector<int>{0, 1}));
  EXPECT_EQ(three.tp(), 2);
  // A box far larger than both vehicles: IoU 100/2000 = 0.05 < 0.1 with
  // each, so it is an FP, and still merged.
  const FrameMatch huge =
      MatchFrame({}, 0, {Vehicle(Span(0, 10)), Vehicle(Span(20, 30))}, {Span(0, 200)});
  EXPECT_EQ(huge.fp(), 1);
  EXPECT_EQ(huge.fn(), 2);
  EXPECT_EQ(huge.merged, (std::vector<int>{0}));
}

TEST(MergedDetectionTest, AccumulatorSumsAndMergePoolsMergedCounts) {
  const std::vector<GtObject> pair = {Vehicle(Span(0, 10)), Vehicle(Span(20, 30))};
  EvaluationAccumulator a, b;
  a.Add(MatchFrame({}, 0, pair, {Span(0, 30)}));                // 1 merged
  a.Add(MatchFrame({}, 1, pair, {Span(0, 10), Span(20, 30)}));  // 0
  b.Add(MatchFrame({}, 0, pair, {Span(0, 30), Span(-5, 35)}));  // 2
  EXPECT_EQ(a.Result(ModpConvention::kF4de).merged, 1);
  EXPECT_EQ(b.Result(ModpConvention::kF4de).merged, 2);
  a.Merge(b);
  EXPECT_EQ(a.Result(ModpConvention::kF4de).merged, 3);
  EXPECT_EQ(EvaluationAccumulator().Result(ModpConvention::kF4de).merged, 0);
}

TEST(AccumulatorTest, ModpConventionsDifferOnFramesWithoutMatches) {
  EvaluationAccumulator acc;
  // Frame 0: one pair with IoU 5/15; frame 1: nothing; frame 2: IoU 1.
  acc.Add(MatchFrame({}, 0, {Vehicle(Span(0, 10))}, {Span(5, 15)}));
  acc.Add(MatchFrame({}, 1, {}, {}));
  acc.Add(MatchFrame({}, 2, {Vehicle(Span(0, 10))}, {Span(0, 10)}));
  const EvaluationResult f4de = acc.Result(ModpConvention::kF4de);
  EXPECT_EQ(f4de.frames, 3);
  EXPECT_EQ(f4de.frames_with_matches, 2);
  EXPECT_NEAR(f4de.n_modp_f4de, (1.0 / 3.0 + 1.0) / 2.0, kEps);
  EXPECT_NEAR(f4de.n_modp_clear, (1.0 / 3.0 + 1.0) / 3.0, kEps);
  EXPECT_EQ(f4de.n_modp, f4de.n_modp_f4de);
  EXPECT_EQ(acc.Result(ModpConvention::kClear).n_modp, f4de.n_modp_clear);
}

TEST(AccumulatorTest, MergePoolsCountsAndFrames) {
  EvaluationAccumulator a, b, both;
  const FrameMatch m1 = MatchFrame({}, 0, {Vehicle(Span(0, 10))}, {Span(5, 15), Span(40, 50)});
  const FrameMatch m2 =
      MatchFrame({}, 0, {Vehicle(Span(0, 10)), Vehicle(Span(20, 30))}, {Span(0, 10)});
  a.Add(m1);
  b.Add(m2);
  both.Add(m1);
  both.Add(m2);
  a.Merge(b);
  const EvaluationResult r = a.Result(ModpConvention::kF4de);
  const EvaluationResult expected = both.Result(ModpConvention::kF4de);
  EXPECT_EQ(r.tp, 2);
  EXPECT_EQ(r.fp, 1);
  EXPECT_EQ(r.fn, 1);
  EXPECT_EQ(r.tp, expected.tp);
  EXPECT_DOUBLE_EQ(r.n_modp, expected.n_modp);
  EXPECT_NEAR(r.precision, 2.0 / 3.0, kEps);
  EXPECT_NEAR(r.recall, 2.0 / 3.0, kEps);
  EXPECT_NEAR(r.f_score, 2.0 / 3.0, kEps);
  EXPECT_NEAR(r.n_moda, 1.0 - 2.0 / 3.0, kEps);
}

TEST(MetricsTest, EmptyDenominatorsHaveDocumentedValues) {
  EXPECT_EQ(Precision(0, 0), 1.0);
  EXPECT_EQ(Recall(0, 0), 1.0);
  EXPECT_EQ(FScore(0.0, 0.0), 0.0);
  EXPECT_EQ(NModa(0, 0, 0), 1.0);
  EXPECT_EQ(NModa(0, 3, 0), -2.0);
  const EvaluationResult empty = EvaluationAccumulator().Result(ModpConvention::kClear);
  EXPECT_EQ(empty.n_modp, 0.0);
  EXPECT_EQ(empty.n_modp_f4de, 0.0);
  EXPECT_EQ(empty.f_score, 1.0);  // P = R = 1: nothing to find, nothing wrong
  // No GT at all and one FP: P = 0, R = 1, f = 0.
  EvaluationAccumulator fp_only;
  fp_only.Add(MatchFrame({}, 0, {}, {Span(0, 10)}));
  const EvaluationResult r = fp_only.Result(ModpConvention::kF4de);
  EXPECT_EQ(r.precision, 0.0);
  EXPECT_EQ(r.recall, 1.0);
  EXPECT_EQ(r.f_score, 0.0);
  EXPECT_EQ(r.n_moda, 0.0);
}

TEST(EvaluationOptionsTest, RejectsBadValuesNamingTheKey) {
  EvaluationOptions o;
  o.iou_threshold = 0.0;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.iou_threshold = 1.5;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.first_frame = 10;
  o.last_frame = 5;
  try {
    o.Check();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("evaluation.last_frame"), std::string::npos) << e.what();
  }
  o.last_frame = -1;
  EXPECT_NO_THROW(o.Check());
  EXPECT_THROW(MatchFrame(EvaluationOptions{.iou_threshold = -1}, 0, {}, {}), Error);
}

TEST(EvaluationOptionsTest, EnumsRoundTripThroughText) {
  EvaluationOptions o;
  OptionSet set(EvaluationOptions::kSection);
  o.DescribeFields(&set);
  set.SetFromText("dnc_overlap", "any");
  set.SetFromText("modp_convention", "clear");
  EXPECT_EQ(o.dnc_overlap, DncOverlap::kAny);
  EXPECT_EQ(o.modp_convention, ModpConvention::kClear);
  EXPECT_THROW(set.SetFromText("modp_convention", "mean"), Error);
  DncOverlap d{};
  EXPECT_TRUE(FromString(ToString(DncOverlap::kKernel), &d));
  EXPECT_EQ(d, DncOverlap::kKernel);
}

}  // namespace
}  // namespace aerostack
