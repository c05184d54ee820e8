#include "aerostack/evaluation/sequence_evaluation.h"

#include <gtest/gtest.h>

#include <fstream>

#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

constexpr double kEps = 1e-12;

// A small synthetic sequence: per frame three vehicles of w x h = 10 x 20
// moving right, plus a bicycle (DCO) on even frames.
GroundTruth MakeGroundTruth(int frames) {
  GroundTruth gt;
  for (int f = 0; f < frames; ++f) {
    for (int id = 0; id < 3; ++id) {
      gt.objects.push_back({.frame = f, .id = id, .box = {30.0 * id + f, 50.0 + 40 * id, 10, 20}});
    }
    if (f % 2 == 0) {
      gt.objects.push_back({.frame = f,
                            .id = 9,
                            .box = {200, 200, 4, 8},
                            .consider = false,
                            .object_class = ObjectClass::kBicycle});
    }
  }
  return gt;
}

std::vector<FrameDetections> Shifted(const GroundTruth& gt, double dx, double dy,
                                     bool include_dco) {
  std::map<int, std::vector<Detection>> by_frame;
  for (const GtObject& o : gt.objects) {
    if (!o.consider && !include_dco) continue;
    Detection d;
    d.box = {o.box.x + dx, o.box.y + dy, o.box.w, o.box.h};
    by_frame[o.frame].push_back(d);
  }
  std::vector<FrameDetections> out;
  for (auto& [f, d] : by_frame) out.push_back({f, d});
  return out;
}

TEST(SequenceEvaluationTest, GroundTruthAgainstItselfIsPerfect) {
  const GroundTruth gt = MakeGroundTruth(12);
  const SequenceEvaluation e = EvaluateSequence({}, gt, Shifted(gt, 0, 0, true));
  EXPECT_EQ(e.result.tp, 36);
  EXPECT_EQ(e.result.fp, 0);
  EXPECT_EQ(e.result.fn, 0);
  EXPECT_EQ(e.result.dnc_excused, 6);  // detections on the bicycle
  EXPECT_EQ(e.result.frames, 12);
  EXPECT_DOUBLE_EQ(e.result.f_score, 1.0);
  EXPECT_DOUBLE_EQ(e.result.n_moda, 1.0);
  EXPECT_DOUBLE_EQ(e.result.n_modp, 1.0);
  EXPECT_DOUBLE_EQ(e.result.n_modp_clear, 1.0);
}

TEST(SequenceEvaluationTest, GroundTruthFileScoredAgainstItselfIsPerfect) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/gt.txt";
  {
    std::ofstream out(path);
    for (const GtObject& o : MakeGroundTruth(8).objects) out << FormatMotGroundTruthLine(o);
  }
  const GroundTruth gt = ReadGroundTruth(path);
  const SequenceEvaluation e = EvaluateSequence({}, gt, ReadMotDetections(path, false));
  EXPECT_EQ(e.result.tp, 24);
  EXPECT_EQ(e.result.fp + e.result.fn, 0);
  EXPECT_DOUBLE_EQ(e.result.f_score, 1.0);
  EXPECT_DOUBLE_EQ(e.result.n_modp, 1.0);
}

TEST(SequenceEvaluationTest, ShiftedBoxesGiveClosedFormIou) {
  // A w x h box shifted by (dx, dy), 0 <= dx < w, 0 <= dy < h, overlaps its
  // original by (w-dx)(h-dy): IoU = I / (2wh - I).
  const double w = 10, h = 20;
  const GroundTruth gt = MakeGroundTruth(10);
  for (const auto& [dx, dy] : std::vector<std::pair<double, double>>{
           {1, 0}, {0, 5}, {2.5, 3.5}, {-4, 7}, {6, -12}, {0.25, 0.75}}) {
    const double inter = (w - std::fabs(dx)) * (h - std::fabs(dy));
    const double iou = inter / (2 * w * h - inter);
    const SequenceEvaluation e = EvaluateSequence({}, gt, Shifted(gt, dx, dy, false));
    const std::string what = "shift " + std::to_string(dx) + "," + std::to_string(dy);
    if (iou >= 0.1) {
      EXPECT_EQ(e.result.tp, 30) << what;
      EXPECT_EQ(e.result.fp + e.result.fn, 0) << what;
      EXPECT_NEAR(e.result.n_modp, iou, kEps) << what;
    } else {
      EXPECT_EQ(e.result.tp, 0) << what;
      EXPECT_EQ(e.result.fp, 30) << what;
      EXPECT_EQ(e.result.fn, 30) << what;
      EXPECT_EQ(e.result.n_modp, 0.0) << what;
    }
  }
}

TEST(SequenceEvaluationTest, FramesWithoutDetectionsCountAsMisses) {
  const GroundTruth gt = MakeGroundTruth(10);
  std::vector<FrameDetections> det = Shifted(gt, 0, 0, false);
  det.erase(det.begin() + 3, det.begin() + 5);  // frames 3 and 4 lose all detections
  const SequenceEvaluation e = EvaluateSequence({}, gt, det, /*keep_frames=*/true);
  EXPECT_EQ(e.result.frames, 10);
  EXPECT_EQ(e.result.tp, 24);
  EXPECT_EQ(e.result.fn, 6);
  EXPECT_EQ(e.result.frames_with_matches, 8);
  EXPECT_DOUBLE_EQ(e.result.n_modp_f4de, 1.0);
  EXPECT_DOUBLE_EQ(e.result.n_modp_clear, 0.8);
  ASSERT_EQ(e.frames.size(), 10u);
  EXPECT_EQ(e.frames[3].frame, 3);
  EXPECT_EQ(e.frames[3].fn(), 3);
}

TEST(SequenceEvaluationTest, FrameRangeRestrictsAndOutsideDetectionsAreCounted) {
  const GroundTruth gt = MakeGroundTruth(10);  // frames 0..9
  std::vector<FrameDetections> det = Shifted(gt, 0, 0, false);
  Detection extra;
  extra.box = {0, 0, 10, 20};
  det.push_back({12, {extra, extra}});
  det.push_back({15, {extra}});
  EvaluationOptions options;
  options.first_frame = 2;
  options.last_frame = 5;
  const SequenceEvaluation e = EvaluateSequence(options, gt, det);
  EXPECT_EQ(e.first_frame, 2);
  EXPECT_EQ(e.last_frame, 5);
  EXPECT_EQ(e.result.frames, 4);
  EXPECT_EQ(e.result.tp, 12);
  EXPECT_EQ(e.result.fp, 0);
  EXPECT_EQ(e.detections_outside_gt, 3);
  EXPECT_EQ(e.detection_frames_outside_gt, 2);
  // A range beyond the ground truth is clipped to it.
  options.first_frame = 8;
  options.last_frame = 100;
  EXPECT_EQ(EvaluateSequence(options, gt, det).result.frames, 2);
  options.first_frame = 50;
  const SequenceEvaluation none = EvaluateSequence(options, gt, det);
  EXPECT_EQ(none.result.frames, 0);
  EXPECT_EQ(none.result.tp + none.result.fp + none.result.fn, 0);
}

TEST(SequenceEvaluationTest, GtFramesWithoutObjectsInsideTheRangeStillCount) {
  GroundTruth gt;
  gt.objects.push_back({.frame = 0, .box = {0, 0, 10, 10}});
  gt.objects.push_back({.frame = 4, .box = {0, 0, 10, 10}});
  Detection d;
  d.box = {50, 50, 10, 10};
  const SequenceEvaluation e = EvaluateSequence({}, gt, {{2, {d}}});
  EXPECT_EQ(e.result.frames, 5);
  EXPECT_EQ(e.result.fp, 1);  // frame 2 has no GT but is annotated range
  EXPECT_EQ(e.result.fn, 2);
}

}  // namespace
}  // namespace aerostack
