// Merged detections (metrics.h) binned by how fast the vehicles they hold
// move apart [not a paper metric]. Image stacking separates two
// vehicles only when one moves through the other's stack: a partner that
// moves less than its own length over the H layers stays in the median. The
// bins say which merges stacking can remove at all.
//
// For a detection of frame t holding the centres of two or more non-DCO GT
// boxes (the metrics' merged rule): each vehicle's image velocity is
//   v = (centre(t + window) - centre(t - window)) / (2 window)   px/frame,
// from its own GT boxes (same id); the detection's relative speed is the
// largest |v_a - v_b| over its vehicles. The camera's motion cancels in the
// difference up to its rotation and scale change over the window. A vehicle
// without a box `window` frames before or after makes the speed unknown.
// Frames are the ground truth's, limited by EvaluationOptions' frame range.
#pragma once

#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/io/detections.h"
#include "aerostack/io/ground_truth.h"

namespace aerostack {

struct MergeSpeedBins {
  std::vector<double> edges;      // ascending, px/frame
  std::vector<long long> counts;  // edges.size() + 1: [0, e0), [e0, e1), ..., [e_last, inf)
  long long unknown = 0;          // merged detections of unknown relative speed
  long long total() const;
};

// Throws aerostack::Error for edges that are not finite, positive and
// ascending, or window outside [1, 10000].
MergeSpeedBins BinMergedBySpeed(const EvaluationOptions& options, const GroundTruth& gt,
                                const std::vector<FrameDetections>& detections,
                                const std::vector<double>& edges, int window);

// One line: "merged detections by relative speed (px/frame, +-W frames): <0.2: N ...".
std::string FormatMergeSpeedBins(const MergeSpeedBins& bins, int window);

}  // namespace aerostack
