// Estimates the ground sampling distance (m/px) of footage that does not
// state it, from the moving vehicles it shows.
//
// The pipeline runs with the model-free segmentation (stacking off) over the
// first frames at a ladder of GSD hypotheses g_k = min_gsd * ratio^k. Its
// metric parameters (cluster linkage, ROI extension, structuring elements)
// are sized for vehicles, so at the hypothesis that matches the footage the
// segmentation closes around the vehicles, while at a wrong one it fills the
// motion ROIs or merges neighbours: the median long side of the boxes clear
// of the frame border, in metres (g_k * L_k), is smallest near the truth.
// The estimate is the vertex of a parabola through log(g_k * L_k) at the
// smallest value and its neighbours, on log(g_k). Hypotheses whose boxes
// span a large part of the frame are measuring the frame and are skipped.
// Measured on real UAV footage and on the simulator: docs/measurements.md
// (GSD estimation); the simulator's boxes follow the ROIs at every
// hypothesis, so there it is not reliable.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aerostack/pipeline/pipeline.h"

namespace aerostack {

class OptionSet;

struct GsdEstimateOptions {
  static constexpr const char* kSection = "gsd_estimate";
  // Frames of the footage the estimate looks at (2 s at 30 Hz: enough for
  // ~10 motion clusters in traffic, short enough to start quickly).
  int frames = 60;
  // Hypothesis ladder, m/px: from a mast a few metres high to an aircraft;
  // sqrt(2) steps keep neighbouring hypotheses within the parabola's reach.
  double min_gsd_m_per_px = 0.03;
  double max_gsd_m_per_px = 1.0;
  double ratio = 1.41421356;
  // Boxes a hypothesis needs before it counts.
  int min_boxes = 10;
  // Boxes closer than this to the frame border are cut and not measured, px.
  double border_px = 3.0;
  // A hypothesis whose median box is longer than this fraction of the
  // frame's short side measures the frame, not the vehicles.
  double max_box_fraction = 0.25;
  void DescribeFields(OptionSet* set);
  void Check() const;
};

struct GsdHypothesisResult {
  double hypothesis_m_per_px = 0;
  int boxes = 0;
  double median_length_px = 0;  // 0 when no box
};

struct GsdEstimate {
  bool success = false;
  double gsd_m_per_px = 0;       // the estimate (0 without success)
  int boxes = 0;                 // boxes of the final run
  double median_length_px = 0;   // their median long side, input px
  std::vector<GsdHypothesisResult> ladder;
  std::string message;           // one line for the log
};

// Runs the estimate on `frames` (CV_8UC1, one size). `base` supplies every
// option but the method, the stacking, the GSD and the threads.
GsdEstimate EstimateGsd(const GsdEstimateOptions& options, const PipelineConfig& base,
                        const std::vector<cv::Mat>& frames);

}  // namespace aerostack
