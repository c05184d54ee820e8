// The ICF + Real AdaBoost vehicle detector (paper Sec. 3.3; METHOD.md item 5):
// a sliding window over an upright search patch at 3 image scales after the
// patch's scale is normalised by the GSD, then non-maximum suppression by IoU
// and classifier confidence.
//
// For each scale s, the patch is resized by f = (gsd_m_per_px /
// model_gsd_m_per_px) * s, its aggregated channels are computed once, and
// every window_width x window_height window on a grid of `stride_cells`
// cells is scored by the boosted trees (with the constant soft cascade when
// `use_cascade`). Windows with less than `min_valid_fraction` of their pixels
// inside the frame (patch.valid) are skipped. A window scoring above the
// threshold yields the model's object box (the vehicle body inside the
// window) mapped back to patch pixels: x_patch = x_resized / f. A patch
// smaller than the window at the coarsest scale is padded with 127 (invalid).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "aerostack/detection/detector_model.h"
#include "aerostack/detection/object_detector.h"

namespace aerostack {

class OptionSet;

struct DetectorOptions {
  static constexpr const char* kSection = "detector";
  // Model file; empty = the shipped model (DefaultDetectorModelPath()).
  std::string model_path;
  // Score threshold on H; used when use_model_threshold is false. 0, the
  // shipped model's own threshold (chosen on held-out real drone images):
  // the model is trained on degraded copies of its images too
  // (training_augmentation.h), so its scores on aerial video from other
  // cameras keep that scale. Detector with median stacking, thresholds
  // -2 / 0 / 2: simulated calm and urban seeds 1-5 mean f 0.935 / 0.938 /
  // 0.942 and 0.867 / 0.881 / 0.874; real M0703, M1303 and EgTest01
  // (recall) best or within 0.02 of their best at 0 (docs/measurements.md,
  // "Detector model").
  double score_threshold = 0.0;
  // Use the threshold stored in the model file (chosen by train-detector).
  bool use_model_threshold = false;
  // Window step in cells of the aggregated channels (1 cell = shrink px at
  // the model GSD; the ACF toolbox uses 1 cell = 4 px).
  int stride_cells = 1;
  // Image rescale factors after GSD normalisation, comma-separated; {1, 0.7,
  // 0.5} covers windows of 16x32, 23x46 and 32x64 px at the model GSD
  // [GUESS, METHOD.md item 5; the paper says only "3 image scales"]: vans,
  // trucks and buses need the coarse scale (docs/measurements.md).
  std::string scales = "1,0.7,0.5";
  // Greedy NMS within one upright patch: a box is suppressed if its IoU with a
  // higher-scoring kept box exceeds this (METHOD.md item 5 project default
  // 0.3 [GUESS, measured]). The patch is upright along the motion, so two
  // vehicles of one lane do not overlap there, while the front and rear half
  // of a bus or truck each give a car-sized box overlapping by ~0.1; 0.05
  // suppresses those (docs/measurements.md).
  double nms_iou = 0.05;
  // GSD the model was trained at and GSD of the input, m/px (paper: ~0.3).
  double model_gsd_m_per_px = 0.3;
  double gsd_m_per_px = 0.3;
  // Windows with fewer valid (in-frame) pixels than this fraction are
  // skipped. A vehicle fills about a quarter of the window (8x16 of 16x32
  // px), so a window with 20 % real pixels can still hold one: a vehicle cut
  // by the frame border, or a truck in a tight ROI scanned at the coarse
  // scale, where the patch is padded with invalid pixels
  // (docs/measurements.md).
  double min_valid_fraction = 0.2;
  // Constant soft cascade (Dollar's cascThr = -1): stop scoring a window as
  // soon as the running sum drops to this value.
  bool use_cascade = true;
  double cascade_threshold = -5.0;

  std::vector<double> ParsedScales() const;  // throws aerostack::Error naming detector.scales
  void DescribeFields(OptionSet* set);
  void Check() const;
};

class VehicleDetector : public ObjectDetector {
 public:
  // Loads the model (options.model_path or the default). Throws aerostack::Error.
  explicit VehicleDetector(const DetectorOptions& options);
  VehicleDetector(const DetectorOptions& options, DetectorModel model);

  void Detect(const SearchPatch& patch, std::vector<ScoredBox>* boxes) const override;
  std::string_view method_name() const override { return "detector"; }

  // Scores all windows of `image` (CV_8UC1; `valid` CV_8UC1 or empty) resized
  // by `factor` (model px per image px) and appends the object boxes, in image
  // pixels, of windows that pass the cascade and score above `threshold`. No NMS.
  void ScanScale(const cv::Mat& image, const cv::Mat& valid, double factor, double threshold,
                 std::vector<ScoredBox>* boxes) const;

  const DetectorModel& model() const { return model_; }
  const DetectorOptions& options() const { return options_; }
  double threshold() const { return threshold_; }

 private:
  DetectorOptions options_;
  DetectorModel model_;
  std::vector<double> scales_;
  double threshold_ = 0.0;
};

// Greedy NMS: sorts by descending score (ties: top-left first) and keeps a box
// unless its IoU with an already kept box exceeds `max_iou`.
void NonMaximumSuppression(double max_iou, std::vector<ScoredBox>* boxes);

}  // namespace aerostack
