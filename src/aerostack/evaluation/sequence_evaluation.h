// Scores a whole sequence: ground truth against the detections of one run,
// frame by frame over the evaluated range (metrics.h has the definitions).
//
// Evaluated frames: every frame of the ground truth's annotated range
// [first GT frame, last GT frame], intersected with the options' frame range
// [first_frame, last_frame]. Frames inside that range without any detection
// still count (their GT objects are misses); frames without GT objects count
// too (their detections are FPs). Detections on frames outside the annotated
// range are not scored; they are counted in `detections_outside_gt` so the
// caller can warn (a detection file longer than its ground truth usually
// means the wrong pairing of files or a 0/1-based frame mix-up).
#pragma once

#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/io/detections.h"
#include "aerostack/io/ground_truth.h"

namespace aerostack {

struct SequenceEvaluation {
  EvaluationAccumulator accumulator;  // for pooling over sequences
  EvaluationResult result;
  // Evaluated range, inclusive; empty (last < first) when nothing overlaps.
  int first_frame = 0;
  int last_frame = -1;
  // The ground truth's annotated range (last < first when it has no boxes).
  int gt_first_frame = 0;
  int gt_last_frame = -1;
  // Detections (and their frames) beyond the ground truth's annotated range.
  long long detections_outside_gt = 0;
  long long detection_frames_outside_gt = 0;
  // Per-frame outcomes, in frame order (only if requested).
  std::vector<FrameMatch> frames;
};

// Throws aerostack::Error for invalid options. `detections` may list frames
// in any order; a frame listed twice has its detections merged. `image`: the
// frames' rectangle, for border FPs (empty: not counted).
SequenceEvaluation EvaluateSequence(const EvaluationOptions& options, const GroundTruth& gt,
                                    const std::vector<FrameDetections>& detections,
                                    bool keep_frames = false, const Box& image = {});

}  // namespace aerostack
