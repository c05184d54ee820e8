// Aggregated channel features (ACF) for grey images: the descriptor of the
// vehicle detector (paper Sec. 3.3, ref 50 = Dollar et al., ICF, BMVC 2009;
// METHOD.md item 5 "Channels").
//
// Channels, computed once per image (or search patch); a window's features
// are then plain lookups (`WindowFeatureOffsets`):
//   0      intensity I in [0, 1], pre-smoothed with convTri(I, pre_smooth_radius)
//   1      normalised gradient magnitude M / (convTri(M, norm_radius) + norm_constant)
//   2..    `orientation_bins` gradient histograms over [0, pi): each pixel adds its
//          normalised magnitude to the two nearest orientation bins, linearly
//          interpolated (Dollar's softBin = 0); spatial binning is hard.
// Every channel is sum-pooled over shrink x shrink pixel cells, then smoothed
// with convTri(., post_smooth_radius). Layout: channel-major, then rows of
// cells: value(c, y, x) = data[(c * cells_h + y) * cells_w + x].
//
// convTri(r) is Dollar's separable triangle filter [1 2 .. r+1 .. 2 1] / (r+1)^2
// with symmetric (edge-duplicating) borders. Gradients are central differences
// [-1 0 1] / 2 in the interior and one-sided differences at the image border.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace aerostack {

class OptionSet;

struct ChannelOptions {
  static constexpr const char* kSection = "detector_channels";
  // Cell size in pixels. Dollar's default is 4; for 16x32 windows that leaves
  // 4x8 cells, too coarse for 10x20 px cars, so 2 (8x16 cells, 1024 features)
  // [GUESS, METHOD.md item 5].
  int shrink = 2;
  // Orientation histogram bins over [0, pi) (Dollar's default, ICF BMVC09).
  int orientation_bins = 6;
  // convTri radius applied to the intensity before everything else (toolbox
  // default for colour channels).
  int pre_smooth_radius = 1;
  // convTri radius of the local magnitude average that normalises M (toolbox
  // default normRad = 5) and the constant added to it (normConst = 0.005).
  int norm_radius = 5;
  double norm_constant = 0.005;
  // convTri radius applied to the aggregated cells (toolbox pPyramid.smooth = 1).
  int post_smooth_radius = 1;

  int num_channels() const { return 2 + orientation_bins; }
  bool operator==(const ChannelOptions&) const = default;
  void DescribeFields(OptionSet* set);
  void Check() const;
};

// Aggregated channels of one image.
struct ChannelImage {
  int cells_w = 0;
  int cells_h = 0;
  int channels = 0;
  std::vector<float> data;  // channels * cells_h * cells_w

  float at(int c, int y, int x) const { return data[(c * cells_h + y) * cells_w + x]; }
  int plane_size() const { return cells_w * cells_h; }
};

// Reusable full-resolution buffers (keep one per thread; see ComputeChannels).
struct ChannelScratch {
  cv::Mat intensity, smoothed, magnitude, magnitude_avg, orientation, row_tmp;
};

// Computes the channels of a CV_8UC1 image. Pixels beyond the last whole cell
// (image size not a multiple of shrink) are dropped. `scratch` and `out` are
// reused across calls; neither allocates once sizes stop growing.
void ComputeChannels(const ChannelOptions& options, const cv::Mat& grey, ChannelScratch* scratch,
                     ChannelImage* out);

// Offsets of the features of a window of window_w x window_h pixels (both
// multiples of shrink) into ChannelImage::data, relative to the window's
// top-left cell: feature f of the window whose top-left cell is (cx, cy) is
// data[cy * cells_w + cx + offsets[f]]. Feature order is channel-major, then
// cell rows, then cell columns (the same for every image width).
std::vector<int32_t> WindowFeatureOffsets(const ChannelOptions& options, int window_w, int window_h,
                                          int image_cells_w, int image_cells_h);

// Number of features of such a window.
int WindowFeatureCount(const ChannelOptions& options, int window_w, int window_h);

// Dollar's convTri on a CV_32FC1 image (in may equal out).
void ConvTri(const cv::Mat& in, int radius, cv::Mat* out);

}  // namespace aerostack
