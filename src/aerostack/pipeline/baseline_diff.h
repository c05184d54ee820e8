// BASELINE, not the paper's method: camera-motion-compensated three-frame
// differencing, the detector a user would otherwise reach for with OpenCV.
// Every benchmark table shows aerostack against it on the same frames.
//
// With the pipeline's frame-to-frame homographies, frames t-k and t-2k are
// warped into frame t; the foreground is
//   F = (|I_t - W(I_{t-k})| > T) AND (|I_t - W(I_{t-2k})| > T),
// which removes the "ghost" that two-frame differencing leaves at the old
// position. Then morphological opening + closing, 8-connected components and
// a blob filter in square metres. The threshold T is fixed (grey levels).
#pragma once

#include <deque>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aerostack/geometry/homography.h"
#include "aerostack/io/detections.h"

namespace aerostack {

class OptionSet;

struct BaselineDiffOptions {
  static constexpr const char* kSection = "baseline_diff";
  // Frame gap k between the differenced frames. 3 frames at 25 Hz: a car at
  // 30 km/h moves ~3 px at 0.3 m/px, enough to separate it from its ghost.
  int frame_gap = 3;
  // Absolute grey-level difference that counts as change.
  double threshold = 20.0;
  // Blob area limits in square metres (a car is ~8 m^2; 1.5 m^2 keeps
  // motorcycles, 80 m^2 a bus).
  double min_area_m2 = 1.5;
  double max_area_m2 = 80.0;
  // Closing kernel size in metres (joins the parts of one vehicle).
  double closing_m = 1.5;
  void DescribeFields(OptionSet* set);
  void Check() const;
};

class BaselineDiffDetector {
 public:
  BaselineDiffDetector(const BaselineDiffOptions& options, double gsd_m_per_px);
  // H_curr_from_prev maps the previous frame given to this one; `registered`
  // false resets the history (no detections until it refills).
  void Process(const cv::Mat& gray, const Homography& H_curr_from_prev, bool registered,
               std::vector<Detection>* detections);
  void Reset();

 private:
  struct Past {
    cv::Mat image;
    Homography H_curr_from_past;  // past frame -> newest frame
  };
  BaselineDiffOptions options_;
  double gsd_;
  std::deque<Past> history_;
  cv::Mat warped_, diff_a_, diff_b_, mask_, labels_, stats_, centroids_, kernel_;
};

}  // namespace aerostack
