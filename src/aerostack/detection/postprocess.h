// Post-processing shared by both detection methods (paper Sec. 3.3, last
// paragraph; METHOD.md items 4 and 5): duplicate removal, since motion ROIs
// overlap and the same vehicle is found in several of them, and outlier
// removal, since a detection that holds almost no motion vectors is a
// stationary object.
//
//   segmentation: FuseDuplicates   (boxes with IoU > fuse_iou are averaged)
//   detector:     SuppressNonMaxima (greedy by score, IoU > nms_iou dropped)
//   both, after that: RemoveOutliers (< min_motion_vectors positions inside)
//
// All functions work on detections in image coordinates (axis-aligned
// boxes, the hull of the upright patch box; see ToImageDetections).
#pragma once

#include <opencv2/core/types.hpp>
#include <string_view>
#include <vector>

#include "aerostack/detection/search_patch.h"
#include "aerostack/io/detections.h"

namespace aerostack {

class OptionSet;

struct PostprocessOptions {
  static constexpr const char* kSection = "postprocess";
  // Segmentation duplicates: boxes with IoU above this are one object
  // [GUESS, METHOD.md item 4: the paper fuses "all overlapping bounding boxes
  // that exceed a certain IoU threshold"; 0.5 merges the same blob seen from
  // two ROIs but keeps neighbouring vehicles apart].
  double fuse_iou = 0.5;
  // The same for two boxes that both come from stacks [GUESS]: two masters
  // on one vehicle give two boxes on it with IoU 0.3-0.4; 0.2 fuses them
  // (docs/measurements.md).
  double fuse_iou_stacked = 0.2;
  // Detector non-maximum suppression IoU (METHOD.md item 5: 0.3 [GUESS]).
  // Detections come from overlapping ROIs and stacks, and a bus or a van
  // gave two car-sized boxes with IoU 0.15-0.3, one of them a false alarm;
  // 0.15 suppresses it (docs/measurements.md).
  double nms_iou = 0.15;
  // Detections holding fewer motion vector positions than this are
  // stationary and dropped [PAPER: < 4 motion vectors]. 0 disables.
  int min_motion_vectors = 4;
  // A detection's box is cut to the frame; one with less than this fraction
  // of its area in the frame is dropped. A detector window or a stacked
  // vehicle reaches past the border with the vehicle's whole size, so this
  // is the share of the vehicle in view. 0.5: a vehicle more than half out
  // of the frame is not reported, as benchmarks that annotate truncation do
  // not label it (UAVDT: more than 50 % out is not annotated). 0 keeps every
  // box with some area in the frame.
  double min_in_view_fraction = 0.5;

  void DescribeFields(OptionSet* set);
  void Check() const;
};

// Greedy fusion: repeatedly take the highest-scoring remaining detection
// (ties: larger area, then top-left first, then input order) as a seed,
// gather every remaining detection whose IoU with the seed exceeds fuse_iou,
// and replace them by one detection whose box is the mean of the members'
// boxes (a union would inflate it). The fused detection keeps the seed's
// method, source, stack_id and id and the members' highest score. Output is
// in seed order.
void FuseDuplicates(const PostprocessOptions& options, std::vector<Detection>* detections);

// Greedy NMS: keep detections in descending score (same tie order as
// above), dropping every detection whose IoU with a kept one exceeds
// nms_iou. Output is in descending score.
void SuppressNonMaxima(const PostprocessOptions& options, std::vector<Detection>* detections);

// Drops detections whose box (Box::Contains, half-open) holds fewer than
// min_motion_vectors of `motion_vector_positions`. Keeps the order.
void RemoveOutliers(const PostprocessOptions& options,
                    const std::vector<cv::Point2d>& motion_vector_positions,
                    std::vector<Detection>* detections);

// Cuts every box to `frame` and drops those left with no area or with less
// than min_in_view_fraction of their area. Keeps the order.
void KeepInView(const PostprocessOptions& options, const Box& frame,
                std::vector<Detection>* detections);

// The combination for `method` ("segmentation": fuse; "detector": NMS; then
// outlier removal for both). Throws aerostack::Error for another method.
void Postprocess(const PostprocessOptions& options, std::string_view method,
                 const std::vector<cv::Point2d>& motion_vector_positions,
                 std::vector<Detection>* detections);

// Appends the boxes found in `patch` as image-coordinate detections (the
// axis-aligned hull of each mapped box) with the patch's source/stack_id.
void ToImageDetections(const SearchPatch& patch, const std::vector<ScoredBox>& boxes,
                       std::string_view method, std::vector<Detection>* detections);

}  // namespace aerostack
