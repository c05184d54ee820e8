// One image stack: the upright stack areas of a master vector, arranged as an
// accumulation image or a circular buffer (paper Sec. 4.4, Fig. 7; METHOD.md
// items 6 and 7.4).
//
// Geometry: stack pixel (u, v) covers [u, u+1) x [v, v+1) of the upright
// patch; image_from_stack maps continuous patch coordinates to continuous
// image coordinates (the Box convention of geometry/box.h, pixel (c, r)
// covers [c, c+1) x [r, r+1)), so a pixel's centre (u + 1/2, v + 1/2) is
// sampled at image_from_stack * (u + 1/2, v + 1/2). Pixels that fall outside
// the frame are set to 127, the middle of the grey range [PAPER Sec. 4.4.2].
//
// Arrangements:
//  * kAccumulation: uint32 sum + layer counter; stacked = rounded mean of all
//    layers ever added (Eq. 1 with H = number of layers).
//  * kCircularMean: ring of the last `height` layers + running uint16 sum.
//  * kCircularMedian: ring of the last `height` layers; stacked = exact lower
//    median (temporal_median.h). It is computed on demand: one pass if it
//    was computed after the previous layer (the usual case for a stack that
//    is used frame after frame), 8 passes otherwise.
//
// Validity: for every layer that was not wholly inside the frame the inside
// run of each row is kept, with a per-pixel count of stacked layers outside;
// StackedValid() is 255 where more than half of the stacked layers were
// inside, i.e. where the stacked value comes from image data (all 255, shared,
// while no stacked layer was cut by the frame border).
//
// Sampling is our own bilinear affine sampler (SampleUpright), equivalent to
// cv::warpAffine(INTER_LINEAR, BORDER_CONSTANT 127) within 2 grey values on
// smooth images (tested), with 16.16 fixed-point positions; it also yields the
// in-frame runs, so cut layers need no per-pixel mask. On x86 CPUs with AVX2
// it samples 8 pixels per step with gathers (same bytes as the plain loop).
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string_view>
#include <vector>

#include "aerostack/geometry/homography.h"
#include "aerostack/geometry/pixel_convention.h"  // OpenCvMapFromBoxConvention
#include "aerostack/stacking/temporal_median.h"

namespace aerostack {

enum class StackArrangement { kAccumulation, kCircularMean, kCircularMedian };
const char* ToString(StackArrangement a);  // "accumulation", "mean", "median"
bool FromString(std::string_view text, StackArrangement* a);

// Which median kernel ImageStack uses (temporal_median.h). kAuto is the
// production choice (one pass when possible, else bitwise, both with the
// widest vectors the CPU runs); the others exist for benchmarks and tests:
// kAutoBaseline is kAuto with the build's baseline 16-byte vectors.
enum class MedianKernel { kAuto, kAutoBaseline, kBitwise, kNaive };

// Grey value of stack pixels outside the frame [PAPER].
constexpr uint8_t kOutsideFill = 127;

class ImageStack {
 public:
  // width x length pixels (cols x rows); height = circular buffer size in
  // [1, 255] (ignored by kAccumulation).
  ImageStack(StackArrangement arrangement, int width, int length, int height);

  // Empties the stack, keeping its memory.
  void Clear();

  // Samples the upright stack area of `gray` (CV_8UC1) and adds it as the
  // newest layer.
  void AddLayer(const cv::Mat& gray, const Affine2& image_from_stack);
  // Adds a ready layer (CV_8UC1, width x length); `in_frame` (CV_8UC1, 255 =
  // inside) may be empty for all inside; each of its rows must be one run of
  // inside pixels (as for any stack area, a rectangle cut by the frame).
  void AddUprightLayer(const cv::Mat& layer, const cv::Mat& in_frame);

  // Layers in the stack: min(layers added, height) for circular buffers, all
  // layers added for the accumulation image.
  int height() const;
  long long layers_added() const { return layers_added_; }
  int width() const { return width_; }
  int length() const { return length_; }
  StackArrangement arrangement() const { return arrangement_; }

  // The stacked image (CV_8UC1 width x length), computed here if a layer was
  // added since the last call. Requires height() > 0. The returned Mat is
  // never modified later: if a caller still holds it when the stack must be
  // recomputed, the stack writes into a fresh buffer.
  cv::Mat Stacked();
  // 255 where more than half of the stacked layers were inside the frame.
  cv::Mat StackedValid();
  void set_median_kernel(MedianKernel kernel) { kernel_ = kernel; }

  // Bytes held (ring, sums, results), for memory checks.
  size_t memory_bytes() const;

 private:
  bool circular() const { return arrangement_ != StackArrangement::kAccumulation; }
  // Removes the oldest layer from the sums and counts if the ring is full,
  // and returns the Mat the next layer is written to (its slot, or layer_).
  cv::Mat PrepareNextLayer();
  // Folds the layer just written into the sums and counts; `rows` holds the
  // inside run [lo, hi) of each row, null for all inside.
  void CommitLayer(const cv::Mat& layer, const std::vector<int>* rows);
  // Adds +1 or -1 to the outside counts of the pixels outside `rows`.
  void CountOutside(const int* rows, int sign);
  cv::Mat& Writable(cv::Mat* m);

  StackArrangement arrangement_;
  int width_, length_, height_;
  size_t n_;
  long long layers_added_ = 0;
  int next_slot_ = 0;

  std::vector<uint8_t> ring_;             // height_ layers (circular arrangements)
  uint8_t* ring_base_ = nullptr;          // first slot, 64-byte aligned
  size_t slot_stride_ = 0;                // bytes between slots
  std::vector<uint8_t> slot_all_inside_;  // per slot: 1 if the whole layer was inside
  std::vector<uint16_t> slot_rows_;       // per slot: inside run [lo, hi) of each row
  std::vector<uint16_t> sum16_;           // circular mean
  std::vector<uint32_t> sum32_;           // accumulation
  std::vector<uint32_t> outside_count_;   // stacked layers outside the frame, per pixel
  int partial_layers_ = 0;                // stacked layers not wholly inside
  cv::Mat layer_;                         // sampled layer (accumulation)
  std::vector<int> rows_scratch_, sample_rows_;

  cv::Mat stacked_, valid_, all_valid_;
  long long stacked_at_ = -1;  // layers_added_ when stacked_ was computed
  long long valid_at_ = -1;
  MedianKernel kernel_ = MedianKernel::kAuto;
  bool median_state_ok_ = false;  // stacked_ holds the exact median at stacked_at_
  std::vector<uint8_t> median_state_;
};

// Pixels of an upright stack area whose centre maps inside [0, frame.width)
// x [0, frame.height): per row v the run [rows[2v], rows[2v+1]) (empty runs
// have lo == hi). Returns true when the whole area is inside.
bool InFrameRows(const Affine2& image_from_stack, cv::Size stack_size, cv::Size frame,
                 std::vector<int>* rows);

// The same as a mask: 255 inside. Returns true (and leaves *mask untouched)
// when the whole area is inside.
bool InFrameMask(const Affine2& image_from_stack, cv::Size stack_size, cv::Size frame,
                 cv::Mat* mask);

// Samples the upright area of `gray` into *layer (CV_8UC1, its size is the
// stack size), bilinear, equivalent to cv::warpAffine(INTER_LINEAR,
// BORDER_CONSTANT 127) but with exact 127 for every pixel whose centre is
// outside the frame and 1/1024 px weights. *rows as from InFrameRows();
// returns whether the whole area is inside.
// simd = kAvx2 samples 8 pixels per step with gathers (same bytes).
bool SampleUpright(const cv::Mat& gray, const Affine2& image_from_stack, cv::Mat* layer,
                   std::vector<int>* rows, SimdWidth simd = BestSimdWidth());

}  // namespace aerostack
