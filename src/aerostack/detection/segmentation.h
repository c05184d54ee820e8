// Model-free object segmentation in upright search patches (paper Sec. 3.3,
// METHOD.md item 4): gradient magnitude (the CLBP magnitude by default, see
// lbp_gradient.h for why), quantile threshold per patch, morphological closing,
// 8-connected components and a blob filter with sizes in metres. Each blob
// that passes the filter is one detection (its axis-aligned box in the
// upright patch, i.e. aligned with the motion direction).
//
//   q = foreground_quantile * min(1, gsd / quantile_reference_gsd_m);
//   T = magnitude at quantile (1 - q) of the patch's valid pixels
//       (rank ceil((1 - q) * n) - 1 of n, ascending, via std::nth_element);
//   foreground = M > T  (ties at T, and T = 0 with ties at zero, go to the
//                        background, so with distinct magnitudes exactly
//                        n - ceil((1 - q) * n) ~ q * n pixels are foreground).
//
// Pixels with valid == 0 (the 127 fill outside the frame) are ignored, and so
// are valid pixels whose operator support reaches a fill pixel: the step from
// image content to the fill is not an object edge.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string_view>
#include <vector>

#include "aerostack/detection/lbp_gradient.h"
#include "aerostack/detection/object_detector.h"

namespace aerostack {

class OptionSet;

enum class ClosingShape { kCross, kRect, kEllipse };
std::string_view ToString(ClosingShape shape);
bool FromString(std::string_view text, ClosingShape* shape);

struct SegmentationOptions {
  static constexpr const char* kSection = "segmentation";
  // Magnitude operator and its parameters (keys gradient, lbp_*).
  GradientOptions gradient;
  // Fraction q of a patch's valid pixels taken as foreground [PAPER: 0.15,
  // "15 % of the pixels inside a motion ROI belong to moving objects"].
  double foreground_quantile = 0.15;
  // The GSD at which foreground_quantile holds, m/px: at a finer GSD g the
  // fraction is q * g / quantile_reference_gsd_m (0 = q at every GSD)
  // [PAPER: q = 0.15 at ~0.3 m/px]. A vehicle's outline, where the
  // magnitude is high, grows with its perimeter (1/g) and the patch with its
  // area (1/g^2), so the share of outline pixels falls with g; a fixed 15 %
  // at 0.2 m/px also takes shadow, road texture and the gaps to neighbouring
  // cars, and the closing joins them into boxes that hold several vehicles.
  // UAVDT M0703 / M1303 with median stacking: f 0.818 / 0.708 against 0.751
  // / 0.614. Coarser than the reference q stays: no real footage there to
  // measure it on (docs/measurements.md, real footage).
  double quantile_reference_gsd_m = 0.3;
  // Closing structuring element: shape and size in px (odd; 1 = no closing)
  // [GUESS: METHOD.md proposes a 3x3 cross or a 5x5 ellipse]. A 7x7 square
  // joins the front and rear halves of a car (its roof has no gradient) that
  // a 3x3 cross leaves as two detections (docs/measurements.md).
  ClosingShape closing_shape = ClosingShape::kRect;
  int closing_size_px = 7;
  // Length of the closing element along the motion direction (the upright
  // patch's rows), px, odd; 0 = closing_size_px (a square element).
  int closing_length_px = 0;
  // Ground sampling distance of the patch, m/px, to convert the blob sizes
  // below [PAPER: ~0.3 m/px].
  double gsd_m_per_px = 0.3;
  // Blob filter [GUESS, METHOD.md item 4]: minimum area (25 px at 0.3 m/px),
  // minimum short and long side of the blob box (3 and 6 px), maximum long
  // side (a long truck). Blobs outside these limits are dropped.
  double min_area_m2 = 2.25;
  double min_short_side_m = 0.9;
  double min_long_side_m = 1.8;
  double max_long_side_m = 25.0;
  // Maximum long / short side of a blob box found in a stacked patch (0 =
  // no limit) [GUESS, measured]. Lane markings parallel to the motion stay
  // sharp in a stack (a line shifted along itself is unchanged) while the
  // vehicle beside them and the background blur, so segmentation in a stack
  // found them as thin blobs along the whole patch (e.g. 6 x 77 px), most of
  // the stacks' false alarms. A car is ~2:1, so 4 keeps every vehicle
  // (docs/measurements.md). Motion ROIs keep such blobs: there they are
  // mostly a vehicle joined to a marking, and a limit there cost recall.
  double max_stack_aspect_ratio = 4.0;
  // Each blob box is shrunk by this much on every side, px. The magnitude
  // ring of a step edge straddles it (Sobel and CLBP: one pixel outside, one
  // inside), so the raw box of a clean outline is one pixel too large on each
  // side. 0 keeps the raw box: an inset of 1 px raises the mean IoU but
  // loses partial blobs below IoU 0.1 (bench/segmentation_bench.cc).
  double box_inset_px = 0.0;
  // Splitting of blobs that hold several vehicles [GUESS]. The closing that
  // joins a car's halves also joins cars queued one behind the other or side
  // by side in neighbouring lanes. A blob longer along the motion than
  // split_length_m or wider across it than split_width_m is closed again
  // from its own foreground with a split_closing_px square; when that leaves
  // two or more parts of at least part_min_length_m x part_min_width_m each
  // (a car, not a car's front or rear half), each part is a detection.
  // A bus keeps its sides joined and stays one blob; a part must be longer
  // than the halves of a 6 m car with their edge rings (3.3 m at 0.3 m/px).
  // UAVDT M0703 / M1303, median stacking: f 0.839 / 0.744 against 0.814 /
  // 0.700, merged boxes 653 / 1,722 against 1,261 / 2,135; simulator presets
  // (seeds 1-10) -0.003 to +0.018 (docs/measurements.md). 0 = no splitting.
  int split_closing_px = 3;
  double split_length_m = 7.0;
  double split_width_m = 2.7;
  double part_min_length_m = 3.5;
  double part_min_width_m = 1.2;

  void DescribeFields(OptionSet* set);
  void Check() const;
};

// One blob of a segmented patch (patch coordinates).
struct Blob {
  Box box;
  int area_px = 0;
  double mean_magnitude = 0;
};

// Binary foreground of `patch` (255 = foreground) after the quantile
// threshold, before closing. Exposed for tests and visualisation.
void SegmentForeground(const SegmentationOptions& options, const SearchPatch& patch,
                       cv::Mat* foreground);

// All blobs that pass the filter, in label order (top to bottom).
void SegmentBlobs(const SegmentationOptions& options, const SearchPatch& patch,
                  std::vector<Blob>* blobs);

class Segmenter : public ObjectDetector {
 public:
  // Throws aerostack::Error for bad options.
  explicit Segmenter(const SegmentationOptions& options);
  // Appends one box per blob; score = 1 (segmentation has no confidence).
  void Detect(const SearchPatch& patch, std::vector<ScoredBox>* boxes) const override;
  std::string_view method_name() const override { return "segmentation"; }
  const SegmentationOptions& options() const { return options_; }

 private:
  SegmentationOptions options_;
};

}  // namespace aerostack
