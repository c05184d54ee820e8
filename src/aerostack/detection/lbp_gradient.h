// Gradient magnitude operators for the model-free object segmentation (paper
// Sec. 3.3, METHOD.md item 4).
//
// The paper computes "gradient magnitudes using local binary patterns"
// (Teutsch & Beyerer, ACCV 2012 workshops). That formula could not be
// retrieved; kLbp implements the reconstruction of METHOD.md item 4 [GUESS]:
//
//   For pixel c with grey value g_c, sample P neighbours g_p on a circle of
//   radius R (bilinear), phi_p = 2*pi*p/P. Local mean
//     mu = (g_c + sum_p g_p) / (P + 1),   s_p = [g_p >= mu + t].
//   U = number of 0/1 transitions of s around the circle. If U == 2 (one
//   bright arc B, one dark arc D):  M = mean_{p in B} g_p - mean_{p in D} g_p.
//   Otherwise (U == 0 flat, U > 2 noise/texture):  M = 0.
//
// On an ideal step edge of height h the two pixels beside the step get
// M = h exactly (P = 8, R = 1.5), flat areas get 0, and most pixels of pure
// noise get 0 because their patterns are not uniform: that is what makes the
// operator noise resistant compared with Sobel.
//
// Alternatives (only the ranking of magnitudes matters, because segmentation
// thresholds at a quantile); GradientOptions::op says which is the default
// and the measurement behind it:
//   kSobel: sqrt(gx^2 + gy^2) / 4 of the 3x3 Sobel derivatives (a step of
//           height h gives h on both sides of the step);
//   kClbp:  CLBP magnitude component (Guo, Zhang, Zhang, TIP 2010),
//           M = mean_p |g_p - g_c| over the same P, R circle.
// All operators replicate the patch border.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string_view>

namespace aerostack {

class OptionSet;

enum class GradientOperator { kLbp, kSobel, kClbp };
std::string_view ToString(GradientOperator op);
bool FromString(std::string_view text, GradientOperator* op);

// Part of the "segmentation" section (SegmentationOptions embeds it).
struct GradientOptions {
  static constexpr const char* kSection = "segmentation";
  // Magnitude operator. The paper uses an LBP gradient whose formula could
  // not be retrieved; among the LBP reconstruction, Sobel and the CLBP
  // magnitude, clbp gives the best blob boxes (bench/segmentation_bench.cc,
  // docs/measurements.md). The LBP reconstruction answers up to 2 px outside
  // an edge (0.48 of the step at R = 1.5), which inflates blob boxes.
  GradientOperator op = GradientOperator::kClbp;
  // Number of circle samples P [GUESS, the standard LBP_{8,R}].
  int lbp_points = 8;
  // Circle radius R in px [GUESS]: 1.5 px reaches just past the 3x3
  // neighbourhood, so the diagonal samples mix two pixels and a straight step
  // is seen by three neighbours on one side.
  double lbp_radius = 1.5;
  // Noise tolerance t in grey levels [GUESS]: a neighbour is bright iff
  // g_p >= mu + t. 0 follows METHOD.md; larger values trade weak edges for
  // fewer responses on sensor noise.
  double lbp_tolerance = 0.0;

  void DescribeFields(OptionSet* set);
  void Check() const;
  // Pixels of border support on each side that the operator reads (1 for
  // Sobel, ceil(R) + 1 for the circle operators).
  int SupportRadius() const;
};

// Computes the magnitude of `gray` (CV_8UC1) into `magnitude` (CV_32FC1, same
// size; reallocated only if the size changes). Thread-safe; uses per-thread
// scratch buffers.
void ComputeGradientMagnitude(const GradientOptions& options, const cv::Mat& gray,
                              cv::Mat* magnitude);

}  // namespace aerostack
