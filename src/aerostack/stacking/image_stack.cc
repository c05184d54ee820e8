#include "aerostack/stacking/image_stack.h"

#include <algorithm>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "aerostack/stacking/temporal_median.h"
#include "aerostack/util/error.h"

namespace aerostack {

const char* ToString(StackArrangement a) {
  switch (a) {
    case StackArrangement::kAccumulation:
      return "accumulation";
    case StackArrangement::kCircularMean:
      return "mean";
    case StackArrangement::kCircularMedian:
      return "median";
  }
  return "?";
}

bool FromString(std::string_view text, StackArrangement* a) {
  if (text == "accumulation")
    *a = StackArrangement::kAccumulation;
  else if (text == "mean")
    *a = StackArrangement::kCircularMean;
  else if (text == "median")
    *a = StackArrangement::kCircularMedian;
  else
    return false;
  return true;
}

Affine2 OpenCvMapFromBoxConvention(const Affine2& A) {
  // x_cv = A * (u_cv + 1/2, v_cv + 1/2) - 1/2
  Affine2 M = A;
  M(0, 2) += 0.5 * (A(0, 0) + A(0, 1)) - 0.5;
  M(1, 2) += 0.5 * (A(1, 0) + A(1, 1)) - 0.5;
  return M;
}

bool InFrameMask(const Affine2& A, cv::Size stack_size, cv::Size frame, cv::Mat* mask) {
  const double W = frame.width, H = frame.height;
  bool all_inside = true;
  for (double v : {0.5, stack_size.height - 0.5}) {
    for (double u : {0.5, stack_size.width - 0.5}) {
      const cv::Point2d p = Apply(A, {u, v});
      if (!(p.x >= 0 && p.x < W && p.y >= 0 && p.y < H)) all_inside = false;
    }
  }
  if (all_inside) return true;  // the area is convex: its pixel centres are inside too
  mask->create(stack_size, CV_8UC1);
  for (int v = 0; v < stack_size.height; ++v) {
    uint8_t* row = mask->ptr<uint8_t>(v);
    const double vc = v + 0.5;
    double x = A(0, 0) * 0.5 + A(0, 1) * vc + A(0, 2);
    double y = A(1, 0) * 0.5 + A(1, 1) * vc + A(1, 2);
    for (int u = 0; u < stack_size.width; ++u) {
      row[u] = (x >= 0 && x < W && y >= 0 && y < H) ? 255 : 0;
      x += A(0, 0);
      y += A(1, 0);
    }
  }
  return false;
}

ImageStack::ImageStack(StackArrangement arrangement, int width, int length, int height)
    : arrangement_(arrangement), width_(width), length_(length), height_(height) {
  AEROSTACK_CHECK(width >= 1 && length >= 1);
  AEROSTACK_CHECK(height >= 1 && height <= 255);
  n_ = static_cast<size_t>(width) * static_cast<size_t>(length);
  inside_count_.assign(n_, 0);
  if (circular()) {
    // Slots start on 64-byte boundaries: the median kernels then load whole
    // cache lines (unaligned slots cost ~40% in the one-pass kernel).
    slot_stride_ = (n_ + 63) & ~size_t{63};
    ring_.assign(slot_stride_ * static_cast<size_t>(height_) + 64, kOutsideFill);
    const uintptr_t address = reinterpret_cast<uintptr_t>(ring_.data());
    ring_base_ = ring_.data() + ((64 - address % 64) % 64);
    slot_all_inside_.assign(static_cast<size_t>(height_), 1);
    slot_inside_bits_.assign(((n_ + 7) / 8) * static_cast<size_t>(height_), 0);
    if (arrangement_ == StackArrangement::kCircularMean) sum16_.assign(n_, 0);
    if (arrangement_ == StackArrangement::kCircularMedian) median_state_.assign(n_, 0);
  } else {
    sum32_.assign(n_, 0);
    layer_.create(length_, width_, CV_8UC1);
  }
}

void ImageStack::Clear() {
  layers_added_ = 0;
  next_slot_ = 0;
  std::fill(inside_count_.begin(), inside_count_.end(), 0u);
  std::fill(sum16_.begin(), sum16_.end(), uint16_t{0});
  std::fill(sum32_.begin(), sum32_.end(), 0u);
  std::fill(slot_all_inside_.begin(), slot_all_inside_.end(), uint8_t{1});
  stacked_at_ = -1;
  valid_at_ = -1;
  median_state_ok_ = false;
}

int ImageStack::height() const {
  if (!circular()) return static_cast<int>(std::min<long long>(layers_added_, 1LL << 30));
  return static_cast<int>(std::min<long long>(layers_added_, height_));
}

cv::Mat ImageStack::PrepareNextLayer() {
  if (!circular()) return layer_;
  const size_t slot = static_cast<size_t>(next_slot_);
  uint8_t* data = ring_base_ + slot * slot_stride_;
  if (layers_added_ >= height_) {
    if (arrangement_ == StackArrangement::kCircularMean) {
      for (size_t i = 0; i < n_; ++i) sum16_[i] = static_cast<uint16_t>(sum16_[i] - data[i]);
    }
    if (slot_all_inside_[slot]) {
      for (size_t i = 0; i < n_; ++i) --inside_count_[i];
    } else {
      const uint8_t* bits = slot_inside_bits_.data() + slot * ((n_ + 7) / 8);
      for (size_t i = 0; i < n_; ++i) inside_count_[i] -= (bits[i >> 3] >> (i & 7)) & 1u;
    }
  }
  return cv::Mat(length_, width_, CV_8UC1, data);
}

void ImageStack::CommitLayer(const cv::Mat& layer, const cv::Mat& in_frame) {
  const uint8_t* px = layer.ptr<uint8_t>(0);
  if (arrangement_ == StackArrangement::kCircularMean) {
    UpdateRunningSum(px, nullptr, n_, sum16_.data());
  } else if (arrangement_ == StackArrangement::kAccumulation) {
    AEROSTACK_CHECK_MSG(layers_added_ < (1LL << 24), "accumulation image would overflow");
    for (size_t i = 0; i < n_; ++i) sum32_[i] += px[i];
  }
  const bool all_inside = in_frame.empty();
  if (all_inside) {
    for (size_t i = 0; i < n_; ++i) ++inside_count_[i];
  } else {
    AEROSTACK_CHECK(in_frame.isContinuous() && in_frame.total() == n_);
    const uint8_t* m = in_frame.ptr<uint8_t>(0);
    for (size_t i = 0; i < n_; ++i) inside_count_[i] += m[i] != 0;
  }
  if (circular()) {
    const size_t slot = static_cast<size_t>(next_slot_);
    slot_all_inside_[slot] = all_inside ? 1 : 0;
    if (!all_inside) {
      uint8_t* bits = slot_inside_bits_.data() + slot * ((n_ + 7) / 8);
      std::memset(bits, 0, (n_ + 7) / 8);
      const uint8_t* m = in_frame.ptr<uint8_t>(0);
      for (size_t i = 0; i < n_; ++i) bits[i >> 3] |= static_cast<uint8_t>((m[i] != 0) << (i & 7));
    }
    next_slot_ = (next_slot_ + 1) % height_;
  }
  ++layers_added_;
}

void ImageStack::AddLayer(const cv::Mat& gray, const Affine2& image_from_stack) {
  AEROSTACK_CHECK(gray.type() == CV_8UC1 && !gray.empty());
  cv::Mat target = PrepareNextLayer();
  cv::warpAffine(gray, target, cv::Mat(OpenCvMapFromBoxConvention(image_from_stack)),
                 cv::Size(width_, length_), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar(kOutsideFill));
  const bool all_inside =
      InFrameMask(image_from_stack, cv::Size(width_, length_), gray.size(), &inside_scratch_);
  if (!all_inside) {
    // Bilinear sampling blends border pixels with the fill; set every pixel
    // whose centre is outside the frame to exactly 127.
    target.setTo(cv::Scalar(kOutsideFill), inside_scratch_ == 0);
  }
  CommitLayer(target, all_inside ? cv::Mat() : inside_scratch_);
}

void ImageStack::AddUprightLayer(const cv::Mat& layer, const cv::Mat& in_frame) {
  AEROSTACK_CHECK(layer.type() == CV_8UC1 && layer.cols == width_ && layer.rows == length_);
  AEROSTACK_CHECK(in_frame.empty() ||
                  (in_frame.type() == CV_8UC1 && in_frame.size() == layer.size()));
  cv::Mat target = PrepareNextLayer();
  layer.copyTo(target);
  cv::Mat mask;
  if (!in_frame.empty()) mask = in_frame.isContinuous() ? in_frame : in_frame.clone();
  CommitLayer(target, mask);
}

cv::Mat& ImageStack::Writable(cv::Mat* m) {
  if (m->empty() || (m->u != nullptr && m->u->refcount > 1)) {
    *m = cv::Mat(length_, width_, CV_8UC1);
  }
  return *m;
}

cv::Mat ImageStack::Stacked() {
  AEROSTACK_CHECK_MSG(layers_added_ > 0, "stacked image of an empty stack");
  if (stacked_at_ == layers_added_) return stacked_;
  cv::Mat& out = Writable(&stacked_);
  uint8_t* dst = out.ptr<uint8_t>(0);
  const int h = height();
  switch (arrangement_) {
    case StackArrangement::kAccumulation:
      MeanFromSum(sum32_.data(), static_cast<uint32_t>(layers_added_), n_, dst);
      break;
    case StackArrangement::kCircularMean:
      MeanFromSum(sum16_.data(), static_cast<uint32_t>(h), n_, dst);
      break;
    case StackArrangement::kCircularMedian:
      if (kernel_ == MedianKernel::kNaive) {
        TemporalMedianNaive(ring_base_, h, n_, slot_stride_, median_state_.data());
      } else if (kernel_ == MedianKernel::kAuto && median_state_ok_ &&
                 stacked_at_ + 1 == layers_added_) {
        TemporalMedianIncremental(ring_base_, h, n_, slot_stride_, median_state_.data());
      } else {
        TemporalMedianBitwise(ring_base_, h, n_, slot_stride_, median_state_.data());
      }
      median_state_ok_ = true;
      std::memcpy(dst, median_state_.data(), n_);
      break;
  }
  stacked_at_ = layers_added_;
  return stacked_;
}

cv::Mat ImageStack::StackedValid() {
  AEROSTACK_CHECK_MSG(layers_added_ > 0, "validity of an empty stack");
  if (valid_at_ == layers_added_) return valid_;
  cv::Mat& out = Writable(&valid_);
  uint8_t* dst = out.ptr<uint8_t>(0);
  const uint32_t h = static_cast<uint32_t>(height());
  for (size_t i = 0; i < n_; ++i) dst[i] = 2 * inside_count_[i] > h ? 255 : 0;
  valid_at_ = layers_added_;
  return valid_;
}

size_t ImageStack::memory_bytes() const {
  return ring_.capacity() + slot_all_inside_.capacity() + slot_inside_bits_.capacity() +
         2 * sum16_.capacity() + 4 * sum32_.capacity() + 4 * inside_count_.capacity() +
         median_state_.capacity() + layer_.total() + inside_scratch_.total() + stacked_.total() +
         valid_.total();
}

}  // namespace aerostack
