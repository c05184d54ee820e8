#include "aerostack/evaluation/score_sweep.h"

#include <gtest/gtest.h>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

constexpr int kFrames = 40;

// One object per frame; frame f has a detection on it scoring f and a false
// alarm far away scoring -f. So at threshold t the hits are the frames
// f >= t and the false alarms the frames f <= -t.
void Scene(GroundTruth* gt, std::vector<FrameDetections>* det) {
  for (int f = 0; f < kFrames; ++f) {
    GtObject o;
    o.frame = f;
    o.id = 1;
    o.box = Box{100, 100, 10, 20};
    gt->objects.push_back(o);
    FrameDetections fd{f, {}};
    Detection hit, miss;
    hit.box = o.box;
    hit.score = f;
    miss.box = Box{400, 300, 10, 20};
    miss.score = -f;
    fd.detections = {hit, miss};
    det->push_back(fd);
  }
}

TEST(ScoreSweepTest, CountsMatchTheScoresOfTheScene) {
  GroundTruth gt;
  std::vector<FrameDetections> det;
  Scene(&gt, &det);
  const std::vector<double> thresholds = ParseThresholdList("-45:45:1", "--score-sweep");
  const std::vector<ScoreSweepRow> rows = SweepScoreThreshold(EvaluationOptions{}, gt, det, thresholds);
  ASSERT_EQ(rows.size(), 91u);
  for (const ScoreSweepRow& r : rows) {
    long long hits = 0, alarms = 0;
    for (int f = 0; f < kFrames; ++f) {
      hits += f >= r.threshold;
      alarms += -f >= r.threshold;
    }
    SCOPED_TRACE(r.threshold);
    EXPECT_EQ(r.result.tp, hits);
    EXPECT_EQ(r.result.fn, kFrames - hits);
    EXPECT_EQ(r.result.fp, alarms);
    EXPECT_EQ(r.result.frames, kFrames);
    EXPECT_DOUBLE_EQ(r.detections_per_frame, static_cast<double>(hits + alarms) / kFrames);
  }
}

TEST(ScoreSweepTest, TwoFoldCalibrationChoosesOnOneFoldAndScoresTheOther) {
  GroundTruth gt;
  std::vector<FrameDetections> det;
  Scene(&gt, &det);
  // Blocks of 10: fold 0 = frames 0-9 and 20-29, fold 1 = 10-19 and 30-39.
  const std::vector<FoldCalibration> folds = CalibrateThresholdTwoFold(
      EvaluationOptions{}, gt, det, ParseThresholdList("-45:45:1", "--score-sweep"), 10, 0.5);
  ASSERT_EQ(folds.size(), 2u);
  // Fold 0: recall >= 0.5 needs 10 of its 20 frames, i.e. t <= 20 (frames 20-29).
  ASSERT_TRUE(folds[0].found);
  EXPECT_DOUBLE_EQ(folds[0].threshold, 20);
  EXPECT_DOUBLE_EQ(folds[0].calibration.recall, 0.5);
  EXPECT_DOUBLE_EQ(folds[0].held_out.recall, 0.5);  // frames 30-39 of 10-19, 30-39
  // Fold 1: t <= 30 (frames 30-39); fold 0 has no frame scoring >= 30.
  ASSERT_TRUE(folds[1].found);
  EXPECT_DOUBLE_EQ(folds[1].threshold, 30);
  EXPECT_DOUBLE_EQ(folds[1].calibration.recall, 0.5);
  EXPECT_DOUBLE_EQ(folds[1].held_out.recall, 0.0);
  EXPECT_EQ(folds[1].held_out.fn, 20);

  // A target that no threshold reaches on a fold.
  const std::vector<FoldCalibration> none =
      CalibrateThresholdTwoFold(EvaluationOptions{}, gt, det, {25, 35}, 10, 1.0);
  EXPECT_FALSE(none[0].found);
  EXPECT_FALSE(none[1].found);
  EXPECT_NE(FormatFoldCalibration(none, 10, 1.0).find("no swept threshold"), std::string::npos);
  EXPECT_THROW(CalibrateThresholdTwoFold(EvaluationOptions{}, gt, det, {0}, 0, 0.5), Error);
  EXPECT_THROW(CalibrateThresholdTwoFold(EvaluationOptions{}, gt, det, {0}, 10, 0), Error);
  EXPECT_THROW(CalibrateThresholdTwoFold(EvaluationOptions{}, gt, det, {0}, 10, 1.5), Error);
}

TEST(ScoreSweepTest, ParsesRangesAndListsAndRejectsBadText) {
  EXPECT_EQ(ParseThresholdList("-4:0:2", "f"), (std::vector<double>{-4, -2, 0}));
  EXPECT_EQ(ParseThresholdList("-4:-1:2", "f"), (std::vector<double>{-4, -2}));
  EXPECT_EQ(ParseThresholdList("0.5:0.5:1", "f"), (std::vector<double>{0.5}));
  EXPECT_EQ(ParseThresholdList("1, 2.5,-3", "f"), (std::vector<double>{1, 2.5, -3}));
  for (const char* bad : {"", "a:b:c", "0:1:0", "0:1:-1", "1:0:1", "0:1", "0:1:1:1", "1,,2",
                          "1,x", "0:1e9:1e-9", "nan", "inf,1"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(ParseThresholdList(bad, "--score-sweep"), Error);
  }
}

}  // namespace
}  // namespace aerostack
