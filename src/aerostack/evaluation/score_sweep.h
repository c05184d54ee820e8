// Precision and recall of one detection file as its score threshold varies,
// for choosing `detector.score_threshold` on a labelled sequence (the paper
// chooses its parameters on SEQ 1, Sec. 5.1).
//
// Row t scores the detections with score >= t (metrics.h, EvaluateSequence);
// the file must come from a run whose own threshold was at most the lowest
// swept one. Filtering after the run equals a run at threshold t as far as
// non-maximum suppression goes (a kept box is suppressed only by boxes that
// score higher); the later duplicate fusion saw the lower-scoring boxes too,
// so the rows are close to, not always equal to, separate runs.
//
// Two-fold check of a chosen threshold: the frames are split into blocks of
// `block_frames` consecutive frames; fold 0 holds the even blocks, fold 1 the
// odd ones. For each fold, the threshold is the highest swept one whose recall
// on that fold reaches `target_recall`, and the other fold's recall at that
// threshold estimates what the choice gives on frames it did not see.
#pragma once

#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/io/detections.h"
#include "aerostack/io/ground_truth.h"

namespace aerostack {

struct ScoreSweepRow {
  double threshold = 0;
  EvaluationResult result;
  double detections_per_frame = 0;  // detections scored (score >= threshold) / evaluated frames
};

// One row per threshold, in the given order. Throws aerostack::Error for
// invalid options.
std::vector<ScoreSweepRow> SweepScoreThreshold(const EvaluationOptions& options,
                                               const GroundTruth& gt,
                                               const std::vector<FrameDetections>& detections,
                                               const std::vector<double>& thresholds);

struct FoldCalibration {
  int fold = 0;
  bool found = false;    // some threshold reaches the target recall on the fold
  double threshold = 0;  // the highest such threshold
  EvaluationResult calibration;  // on the fold
  EvaluationResult held_out;     // on the other fold, at the same threshold
};

// Throws aerostack::Error if block_frames < 1 or target_recall is outside (0, 1].
std::vector<FoldCalibration> CalibrateThresholdTwoFold(
    const EvaluationOptions& options, const GroundTruth& gt,
    const std::vector<FrameDetections>& detections, const std::vector<double>& thresholds,
    int block_frames, double target_recall);

// "A:B:STEP" (inclusive of B when reached) or "t1,t2,...". Throws
// aerostack::Error naming `flag` for malformed text, STEP <= 0 or more than
// 10000 values.
std::vector<double> ParseThresholdList(const std::string& text, const std::string& flag);

// The sweep as a text table (threshold, TP, FP, FN, precision, recall,
// f-score, detections per frame) and the fold lines.
std::string FormatScoreSweep(const std::vector<ScoreSweepRow>& rows);
std::string FormatFoldCalibration(const std::vector<FoldCalibration>& folds, int block_frames,
                                  double target_recall);

}  // namespace aerostack
