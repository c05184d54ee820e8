// Table-1-style statistics of a ground-truth file (paper Sec. 5, Table 1):
// frames, frame rate, moving objects (distinct ids) and single detections
// (boxes), in total and split into vehicles (considered objects) and
// do-not-care objects (consider = 0 or a do-not-care class, as the GT reader
// marks them). The paper's "moving vehicles / single detections" column is
// the number the evaluation's N_G sums to (TP + FN).
#pragma once

#include <map>
#include <string>

#include "aerostack/io/ground_truth.h"

namespace aerostack {

struct GroundTruthStatistics {
  int first_frame = 0;
  int last_frame = -1;
  int frames = 0;            // last_frame - first_frame + 1 (annotated range)
  int annotated_frames = 0;  // frames with at least one box
  double fps = 0.0;
  double duration_s = 0.0;  // frames / fps
  int objects = 0;          // distinct ids
  long long boxes = 0;
  // An id with both considered and do-not-care boxes counts in both.
  int vehicle_objects = 0;
  long long vehicle_boxes = 0;
  int dnc_objects = 0;
  long long dnc_boxes = 0;
  std::map<ObjectClass, long long> boxes_per_class;
};

// fps must be > 0 (AEROSTACK_CHECK); the CLI checks the user's value.
GroundTruthStatistics ComputeGroundTruthStatistics(const GroundTruth& gt, double fps);

// A two-column "quantity  value" table.
std::string FormatStatistics(const std::string& name, const GroundTruthStatistics& stats);

}  // namespace aerostack
