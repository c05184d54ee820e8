// Motion that the stacks leave unexplained (PipelineOptions::
// uncovered_vectors) [GUESS, not in the paper].
//
// A suitable stack replaces its motion cluster's ROI (Sec. 4.5) but is sharp
// only for its master's vehicle. A second vehicle in the same cluster that
// never got a master of its own, because it was only ever detected merged
// with the first, is blurred there and stays undetected for as long as the
// stack serves the cluster. Its motion vectors are the evidence: they lie
// outside every box the cluster's stacks gave. For such a cluster the
// pipeline also searches the ROI in the current frame and keeps a box found
// there when
//   * it holds at least min_vectors of the uncovered vectors,
//   * more uncovered than covered ones (a box over both vehicles holds both),
//   * and the centre of no stacked box (that vehicle again, a larger blob).
// The kept box then starts the second vehicle's master (detection feedback).
#pragma once

#include <opencv2/core/types.hpp>
#include <vector>

#include "aerostack/geometry/box.h"

namespace aerostack {

// A motion vector is covered when it lies inside one of `stack_boxes` grown
// by `margin_px` on each side.
bool IsCovered(cv::Point2d position, const std::vector<Box>& stack_boxes, double margin_px);

// Motion vectors of one cluster (`members`) covered by none of its stacks'
// boxes.
int CountUncovered(const std::vector<cv::Point2d>& members, const std::vector<Box>& stack_boxes,
                   double margin_px);

// Whether `roi_box`, found in the cluster's ROI, is kept (rules above).
bool KeepUncoveredBox(const Box& roi_box, const std::vector<cv::Point2d>& members,
                      const std::vector<Box>& stack_boxes, double margin_px, int min_vectors);

}  // namespace aerostack
