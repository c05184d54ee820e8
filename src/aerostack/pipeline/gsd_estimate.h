// Estimates the ground sampling distance (m/px) of footage that does not
// state it, from the moving vehicles it shows.
//
// The vehicle detector is a scale probe: it was trained on vehicles of one
// size in metres (detector.model_gsd_m_per_px), so its scores are highest
// where the assumed GSD gives the vehicles that size. The pipeline runs with
// the detector at its base scale only (detector.scales = "1", so that no
// other scale can match a wrong hypothesis) and stacking off over the first
// frames, at a ladder of GSD hypotheses g_k = min_gsd * ratio^k. A
// hypothesis's evidence is the mean over frames of the frame's best
// detection score (0 without a positive one). The best coarse hypothesis,
// and the best one not next to it, are refined on fine ladders spanning one
// coarse step on either side: the detector rescans the ROIs found at the
// coarse hypothesis at each fine one, so that the ROIs, which change with
// the hypothesis, add no noise, and there every patch's best score counts,
// not only the frame's best. The fine peak that scores its ROIs higher wins;
// the estimate is the vertex of a parabola through the evidence at it and
// its neighbours, on log(g). The size of segmented boxes is
// no cue: they follow the motion ROIs, which are sized in metres, at every
// hypothesis. Measured on simulated clips of known GSD and on real UAV
// footage: docs/measurements.md (GSD estimation).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aerostack/pipeline/pipeline.h"

namespace aerostack {

class OptionSet;

struct GsdEstimateOptions {
  static constexpr const char* kSection = "gsd_estimate";
  // Frames of the footage the estimate looks at (3 s at 30 Hz: enough for
  // ~10 moving vehicles in traffic, short enough to start quickly).
  int frames = 90;
  // Shorter footage gets no estimate: motion vectors need a few frames of
  // track history first (motion.*), so a handful of frames shows no vehicle.
  int min_frames = 10;
  // Hypothesis ladder, m/px: from a mast a few metres high to an aircraft;
  // sqrt(2) steps: the detector's scores fall by about half one step away
  // from the matching scale, so the parabola through three steps is defined.
  double min_gsd_m_per_px = 0.03;
  double max_gsd_m_per_px = 1.0;
  double ratio = 1.41421356;
  // Positive detections a hypothesis needs before it counts: fewer are
  // chance hits on texture, not a population of vehicles.
  int min_detections = 10;
  // Fine hypotheses per coarse step, on each side of the best coarse one:
  // 4 gives steps of 2^(1/8) = 9 %, below the 20 % the estimate aims at.
  int fine_steps = 4;
  void DescribeFields(OptionSet* set);
  void Check() const;
};

struct GsdHypothesisResult {
  double hypothesis_m_per_px = 0;
  int detections = 0;     // positive detections over all frames
  // Coarse ladder: mean over frames of max(0, best score in the frame);
  // fine ladder: mean over patches of max(0, best score in the patch).
  double evidence = 0;
};

struct GsdEstimate {
  bool success = false;
  double gsd_m_per_px = 0;  // the estimate (0 without success)
  int detections = 0;       // positive detections at the best hypothesis
  double evidence = 0;      // the best hypothesis's evidence
  std::vector<GsdHypothesisResult> ladder;  // the coarse ladder
  std::vector<GsdHypothesisResult> fine;    // around its best, on fixed ROIs
  std::string message;      // one line for the log
};

// Runs the estimate on `frames` (CV_8UC1, one size). `base` supplies every
// option but the method, the stacking, the detector's scales, the GSD and
// the threads.
GsdEstimate EstimateGsd(const GsdEstimateOptions& options, const PipelineConfig& base,
                        const std::vector<cv::Mat>& frames);

}  // namespace aerostack
