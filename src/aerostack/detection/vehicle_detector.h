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
  // Score threshold on H; used when use_model_threshold is false. The
  // shipped model's stored threshold (0, chosen on held-out real drone
  // images) is too strict on aerial video from another camera: on simulated
  // calm / urban (1280x720, 400 frames, seed 1, stacking off) -2 with the
  // cascade at -3 raised the f-score 0.855 -> 0.885 and 0.695 -> 0.770.
  // -2 -> -4 (cascade -3 -> -5, min_valid_fraction 0.2), seed 1 of five
  // presets: urban 0.878 -> 0.894, parked 0.810 -> 0.826, occlusion 0.726 ->
  // 0.761, overtake 0.872 -> 0.890, texture 0.799 -> 0.797, calm unchanged
  // (0.930); -6 gave 0.894 / 0.823 / 0.771 / 0.897 / 0.784, -8 lost more on
  // texture [MEASURED, README "Detection"]. Footage far from the training
  // domain needs its own threshold (README "EgTest01": -12 there).
  double score_threshold = -4.0;
  // Use the threshold stored in the model file (chosen by train-detector).
  bool use_model_threshold = false;
  // Window step in cells of the aggregated channels (1 cell = shrink px at
  // the model GSD; the ACF toolbox uses 1 cell = 4 px).
  int stride_cells = 1;
  // Image rescale factors after GSD normalisation, comma-separated; {1, 0.7,
  // 0.5} covers windows of 16x32, 23x46 and 32x64 px at the model GSD
  // [GUESS, METHOD.md item 5; the paper says only "3 image scales"; measured]:
  // vans, trucks and buses need the coarse scale. Detector f-score, simulated
  // 1280x720, 400 frames, stacking off, {1, 0.8, 0.667} -> {1, 0.7, 0.5}:
  // calm-1 0.909 -> 0.922, calm-2 0.966 -> 0.952, urban-1 0.817 -> 0.852,
  // urban-2 0.860 -> 0.888, parked-1 0.747 -> 0.790, overtake-1 0.788 ->
  // 0.852; {1, 0.75, 0.5} and {1, 0.65, 0.45} are within 0.02 of it, and
  // {1, 0.8, 0.6} was worse (calm-1 0.855).
  std::string scales = "1,0.7,0.5";
  // Greedy NMS within one upright patch: a box is suppressed if its IoU with a
  // higher-scoring kept box exceeds this (METHOD.md item 5 project default
  // 0.3 [GUESS, measured]). The patch is upright along the motion, so two
  // vehicles of one lane do not overlap there, while the front and rear half
  // of a bus or truck each give a car-sized box overlapping by ~0.1.
  // Detector f-score, simulated 1280x720, 400 frames, stacking off, 0.3 ->
  // 0.05: calm-3 0.807 -> 0.870 (false alarms 352 -> 16; a diagonal bus),
  // calm-1 0.922 -> 0.926, urban-1 0.852 -> 0.855, parked-1 0.790 -> 0.792,
  // overtake-1 0.852 -> 0.854; 0.15 changed them by <= 0.003, 0.01 and 0 as
  // 0.05 within 0.002.
  double nms_iou = 0.05;
  // GSD the model was trained at and GSD of the input, m/px (paper: ~0.3).
  double model_gsd_m_per_px = 0.3;
  double gsd_m_per_px = 0.3;
  // Windows with fewer valid (in-frame) pixels than this fraction are
  // skipped. A vehicle fills about a quarter of the window (8x16 of 16x32
  // px), so a window with 20 % real pixels can still hold one: a vehicle cut
  // by the frame border, or a truck in a tight ROI scanned at the coarse
  // scale, where the patch is padded with invalid pixels. Detector f-score
  // (seed 1, stacking off, threshold -2), 0.5 -> 0.2: calm-1 0.927 -> 0.930,
  // calm-2 0.944 -> 0.954, calm-3 0.873 -> 0.923 (two trucks found), urban-1
  // 0.858 -> 0.878; 0.35 and 0.1 are within 0.001 of 0.2 [MEASURED].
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
