#include "aerostack/stacking/image_stack.h"

#include <algorithm>
#include <cstring>
#include <opencv2/imgproc.hpp>
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#define AEROSTACK_AVX2_SAMPLER 1
#endif

#include "aerostack/stacking/temporal_median.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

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
  return EnumFromString(text, {StackArrangement::kAccumulation, StackArrangement::kCircularMean,
                         StackArrangement::kCircularMedian}, a);
}

namespace {

// Narrows [*lo, *hi) to the u with min <= x0 + a u <= max.
void ClipInterval(double x0, double a, double min, double max, double* lo, double* hi) {
  if (std::abs(a) < 1e-12) {
    if (x0 < min || x0 > max) *hi = *lo;
    return;
  }
  double u0 = (min - x0) / a, u1 = (max - x0) / a;
  if (u0 > u1) std::swap(u0, u1);
  *lo = std::max(*lo, u0);
  *hi = std::min(*hi, u1);
}

// The bilinear fast path of SampleUpright: out[i] for the positions
// (X + i dX, Y + i dY) in 16.16 fixed point, i < count, all four neighbours
// inside the frame.
void SampleRunPlain(const uint8_t* base, size_t step, int64_t X, int64_t Y, int64_t dX,
                    int64_t dY, int count, uint8_t* out) {
  for (int i = 0; i < count; ++i, X += dX, Y += dY) {
    const int ix = static_cast<int>(X >> 16), iy = static_cast<int>(Y >> 16);
    const int fx = static_cast<int>((X >> 6) & 1023), fy = static_cast<int>((Y >> 6) & 1023);
    const uint8_t* p = base + static_cast<size_t>(iy) * step + ix;
    const int top = p[0] * 1024 + (p[1] - p[0]) * fx;
    const int bottom = p[step] * 1024 + (p[step + 1] - p[step]) * fx;
    out[i] = static_cast<uint8_t>((top * 1024 + (bottom - top) * fy + (1 << 19)) >> 20);
  }
}

#ifdef AEROSTACK_AVX2_SAMPLER
// SampleRunPlain for 8 pixels per step, the same integer arithmetic in
// 32-bit lanes, so the same bytes. Two 32-bit gathers per step fetch p[0..3]
// and p[step..step+3] (masked in the last step): the caller guarantees ix + 3
// < frame width, and positions, offsets and step below 2^31.
__attribute__((target("avx2"))) void SampleRunAvx2(const uint8_t* base, size_t step, int64_t X,
                                                  int64_t Y, int64_t dX, int64_t dY, int count,
                                                  uint8_t* out) {
  alignas(32) int32_t x0[8], y0[8];
  for (int i = 0; i < 8; ++i) {
    x0[i] = static_cast<int32_t>(X + i * dX);
    y0[i] = static_cast<int32_t>(Y + i * dY);
  }
  __m256i x = _mm256_load_si256(reinterpret_cast<const __m256i*>(x0));
  __m256i y = _mm256_load_si256(reinterpret_cast<const __m256i*>(y0));
  const __m256i dx8 = _mm256_set1_epi32(static_cast<int32_t>(8 * dX));
  const __m256i dy8 = _mm256_set1_epi32(static_cast<int32_t>(8 * dY));
  const __m256i step_v = _mm256_set1_epi32(static_cast<int32_t>(step));
  const __m256i mask10 = _mm256_set1_epi32(1023), byte = _mm256_set1_epi32(255);
  const __m256i half = _mm256_set1_epi32(1 << 19);
  const int* row0 = reinterpret_cast<const int*>(base);
  const int* row1 = reinterpret_cast<const int*>(base + step);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  int done = 0;
  for (; done < count; done += 8) {
    // The last step gathers only the lanes below count (the others read 0).
    const __m256i active = _mm256_cmpgt_epi32(_mm256_set1_epi32(count - done), lane);
    const __m256i ix = _mm256_srai_epi32(x, 16), iy = _mm256_srai_epi32(y, 16);
    const __m256i fx = _mm256_and_si256(_mm256_srli_epi32(x, 6), mask10);
    const __m256i fy = _mm256_and_si256(_mm256_srli_epi32(y, 6), mask10);
    const __m256i offset = _mm256_add_epi32(_mm256_mullo_epi32(iy, step_v), ix);
    const __m256i zero = _mm256_setzero_si256();
    const __m256i g0 = _mm256_mask_i32gather_epi32(zero, row0, offset, active, 1);
    const __m256i g1 = _mm256_mask_i32gather_epi32(zero, row1, offset, active, 1);
    const __m256i p00 = _mm256_and_si256(g0, byte);
    const __m256i p01 = _mm256_and_si256(_mm256_srli_epi32(g0, 8), byte);
    const __m256i p10 = _mm256_and_si256(g1, byte);
    const __m256i p11 = _mm256_and_si256(_mm256_srli_epi32(g1, 8), byte);
    const __m256i top = _mm256_add_epi32(_mm256_slli_epi32(p00, 10),
                                         _mm256_mullo_epi32(_mm256_sub_epi32(p01, p00), fx));
    const __m256i bottom = _mm256_add_epi32(_mm256_slli_epi32(p10, 10),
                                            _mm256_mullo_epi32(_mm256_sub_epi32(p11, p10), fx));
    const __m256i r = _mm256_srai_epi32(
        _mm256_add_epi32(_mm256_add_epi32(_mm256_slli_epi32(top, 10), half),
                         _mm256_mullo_epi32(_mm256_sub_epi32(bottom, top), fy)),
        20);
    const __m128i words =
        _mm_packus_epi32(_mm256_castsi256_si128(r), _mm256_extracti128_si256(r, 1));
    const __m128i bytes = _mm_packus_epi16(words, words);
    if (done + 8 <= count) {
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + done), bytes);
    } else {
      alignas(16) uint8_t last[16];
      _mm_store_si128(reinterpret_cast<__m128i*>(last), bytes);
      std::memcpy(out + done, last, static_cast<size_t>(count - done));
    }
    x = _mm256_add_epi32(x, dx8);
    y = _mm256_add_epi32(y, dy8);
  }
}
#endif

}  // namespace

bool InFrameRows(const Affine2& A, cv::Size stack_size, cv::Size frame, std::vector<int>* rows) {
  const double W = frame.width, H = frame.height;
  const int width = stack_size.width;
  rows->resize(2 * static_cast<size_t>(stack_size.height));
  bool all_inside = true;
  for (int v = 0; v < stack_size.height; ++v) {
    const double vc = v + 0.5;
    // Exactly the per-pixel test of Apply(A, (u + 1/2, v + 1/2)).
    auto inside = [&](int u) {
      const double uc = u + 0.5;
      const double x = A(0, 0) * uc + A(0, 1) * vc + A(0, 2);
      const double y = A(1, 0) * uc + A(1, 1) * vc + A(1, 2);
      return x >= 0 && x < W && y >= 0 && y < H;
    };
    double lo = 0.5, hi = width - 0.5;
    ClipInterval(A(0, 1) * vc + A(0, 2), A(0, 0), 0.0, W, &lo, &hi);
    ClipInterval(A(1, 1) * vc + A(1, 2), A(1, 0), 0.0, H, &lo, &hi);
    int u_lo = width, u_hi = width;
    if (lo <= hi) {
      // Clamp in double before converting (far-away areas give huge bounds).
      u_lo = static_cast<int>(std::clamp(std::ceil(lo - 0.5), 0.0, double(width)));
      u_hi = std::clamp(static_cast<int>(std::clamp(std::floor(hi - 0.5), -1.0, double(width))) + 1,
                        u_lo, width);
      // Settle the ends with the exact test (rounding of the division).
      while (u_lo < u_hi && !inside(u_lo)) ++u_lo;
      while (u_lo > 0 && inside(u_lo - 1)) --u_lo;
      while (u_hi > u_lo && !inside(u_hi - 1)) --u_hi;
      while (u_hi < width && inside(u_hi)) ++u_hi;
      if (u_lo == u_hi) u_lo = u_hi = width;
    }
    (*rows)[2 * v] = u_lo;
    (*rows)[2 * v + 1] = u_hi;
    if (u_lo != 0 || u_hi != width) all_inside = false;
  }
  return all_inside;
}

bool InFrameMask(const Affine2& A, cv::Size stack_size, cv::Size frame, cv::Mat* mask) {
  std::vector<int> rows;
  if (InFrameRows(A, stack_size, frame, &rows)) return true;
  mask->create(stack_size, CV_8UC1);
  mask->setTo(0);
  for (int v = 0; v < stack_size.height; ++v) {
    uint8_t* row = mask->ptr<uint8_t>(v);
    std::fill(row + rows[2 * v], row + rows[2 * v + 1], uint8_t{255});
  }
  return false;
}

bool SampleUpright(const cv::Mat& gray, const Affine2& image_from_stack, cv::Mat* layer,
                   std::vector<int>* rows, SimdWidth simd) {
  AEROSTACK_CHECK(gray.type() == CV_8UC1 && !gray.empty() && layer->type() == CV_8UC1);
  AEROSTACK_CHECK_MSG(simd == SimdWidth::kBaseline || BestSimdWidth() == SimdWidth::kAvx2,
                      "this CPU (or build) has no AVX2 sampler");
  const int width = layer->cols, length = layer->rows;
  const Affine2 M = OpenCvMapFromBoxConvention(image_from_stack);
  const int W = gray.cols, H = gray.rows;
  const bool all_inside = InFrameRows(image_from_stack, layer->size(), gray.size(), rows);
  // Fixed point 16.16 for the positions, 10-bit bilinear weights.
  const int64_t dX = std::llround(M(0, 0) * 65536.0), dY = std::llround(M(1, 0) * 65536.0);
  const uint8_t* base = gray.ptr<uint8_t>(0);
  const size_t step = gray.step[0];
  // The AVX2 run keeps positions (< 2^15 px in 16.16) and offsets in int32.
  const bool use_avx2 = simd == SimdWidth::kAvx2 && W < (1 << 15) && H < (1 << 15) &&
                        step * static_cast<size_t>(H) < (size_t{1} << 31);
  (void)use_avx2;
  // Bilinear with 127 for neighbours outside the frame (BORDER_CONSTANT).
  auto careful = [&](double x, double y) -> uint8_t {
    if (!(x > -1 && x < W && y > -1 && y < H)) return kOutsideFill;
    const double fx0 = std::floor(x), fy0 = std::floor(y);
    const int ix = static_cast<int>(fx0), iy = static_cast<int>(fy0);
    const double fx = x - fx0, fy = y - fy0;
    auto at = [&](int c, int r) -> double {
      return c >= 0 && c < W && r >= 0 && r < H ? base[r * step + c] : kOutsideFill;
    };
    const double top = at(ix, iy) + fx * (at(ix + 1, iy) - at(ix, iy));
    const double bottom = at(ix, iy + 1) + fx * (at(ix + 1, iy + 1) - at(ix, iy + 1));
    return static_cast<uint8_t>(std::lround(top + fy * (bottom - top)));
  };
  for (int v = 0; v < length; ++v) {
    uint8_t* out = layer->ptr<uint8_t>(v);
    const int in_lo = (*rows)[2 * v], in_hi = (*rows)[2 * v + 1];
    const double x0 = M(0, 1) * v + M(0, 2), y0 = M(1, 1) * v + M(1, 2);
    // u where all four bilinear neighbours are inside, with a 1 px margin
    // and 0.05 px for the fixed-point drift along the row; the rest of the
    // inside run takes the careful path.
    double lo = 0, hi = width;
    ClipInterval(x0, M(0, 0), 0.05, W - 1.05, &lo, &hi);
    ClipInterval(y0, M(1, 0), 0.05, H - 1.05, &lo, &hi);
    const double w = width;
    int u_lo = std::clamp(static_cast<int>(std::clamp(std::ceil(lo), -1.0, w)) + 1, in_lo, in_hi);
    int u_hi =
        std::clamp(static_cast<int>(std::clamp(std::floor(hi), 0.0, w + 1)) - 1, in_lo, in_hi);
    if (!(lo <= hi) || u_hi < u_lo) u_hi = u_lo = in_hi;
    std::fill(out, out + in_lo, kOutsideFill);
    for (int u = in_lo; u < u_lo; ++u) out[u] = careful(x0 + M(0, 0) * u, y0 + M(1, 0) * u);
    if (u_lo < u_hi) {  // inside the frame, so the fixed-point values are small
      int64_t X = std::llround((x0 + M(0, 0) * u_lo) * 65536.0);
      int64_t Y = std::llround((y0 + M(1, 0) * u_lo) * 65536.0);
      int u = u_lo;
#ifdef AEROSTACK_AVX2_SAMPLER
      if (use_avx2) {
        // The sub-run whose 32-bit gathers stay inside the row: ix + 3 < W.
        double glo = 0, ghi = width;
        ClipInterval(x0, M(0, 0), 0.05, W - 3.05, &glo, &ghi);
        ClipInterval(y0, M(1, 0), 0.05, H - 1.05, &glo, &ghi);
        const int g_lo = std::clamp(static_cast<int>(std::clamp(std::ceil(glo), -1.0, w)) + 1,
                                    u_lo, u_hi);
        const int g_hi = std::clamp(static_cast<int>(std::clamp(std::floor(ghi), 0.0, w + 1)) - 1,
                                    u_lo, u_hi);
        if (glo <= ghi && g_lo + 8 <= g_hi) {
          SampleRunPlain(base, step, X, Y, dX, dY, g_lo - u, out + u);
          X += (g_lo - u) * dX;
          Y += (g_lo - u) * dY;
          SampleRunAvx2(base, step, X, Y, dX, dY, g_hi - g_lo, out + g_lo);
          X += (g_hi - g_lo) * dX;
          Y += (g_hi - g_lo) * dY;
          u = g_hi;
        }
      }
#endif
      SampleRunPlain(base, step, X, Y, dX, dY, u_hi - u, out + u);
    }
    for (int u = u_hi; u < in_hi; ++u) out[u] = careful(x0 + M(0, 0) * u, y0 + M(1, 0) * u);
    std::fill(out + in_hi, out + width, kOutsideFill);
  }
  return all_inside;
}

ImageStack::ImageStack(StackArrangement arrangement, int width, int length, int height)
    : arrangement_(arrangement), width_(width), length_(length), height_(height) {
  AEROSTACK_CHECK(width >= 1 && length >= 1);
  AEROSTACK_CHECK(height >= 1 && height <= 255);
  n_ = static_cast<size_t>(width) * static_cast<size_t>(length);
  outside_count_.assign(n_, 0);
  if (circular()) {
    // Slots start on 64-byte boundaries: the median kernels then load whole
    // cache lines (unaligned slots cost ~40% in the one-pass kernel).
    slot_stride_ = (n_ + 63) & ~size_t{63};
    ring_.assign(slot_stride_ * static_cast<size_t>(height_) + 64, kOutsideFill);
    const uintptr_t address = reinterpret_cast<uintptr_t>(ring_.data());
    ring_base_ = ring_.data() + ((64 - address % 64) % 64);
    slot_all_inside_.assign(static_cast<size_t>(height_), 1);
    slot_rows_.assign(2 * static_cast<size_t>(length_) * static_cast<size_t>(height_), 0);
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
  std::fill(outside_count_.begin(), outside_count_.end(), 0u);
  partial_layers_ = 0;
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
    if (!slot_all_inside_[slot]) {
      rows_scratch_.assign(slot_rows_.begin() + 2 * length_ * slot,
                           slot_rows_.begin() + 2 * length_ * (slot + 1));
      CountOutside(rows_scratch_.data(), -1);
      --partial_layers_;
    }
  }
  return cv::Mat(length_, width_, CV_8UC1, data);
}

void ImageStack::CountOutside(const int* rows, int sign) {
  const uint32_t delta = static_cast<uint32_t>(sign);  // wraps for -1
  for (int v = 0; v < length_; ++v) {
    uint32_t* count = outside_count_.data() + static_cast<size_t>(v) * width_;
    for (int u = 0; u < rows[2 * v]; ++u) count[u] += delta;
    for (int u = rows[2 * v + 1]; u < width_; ++u) count[u] += delta;
  }
}

void ImageStack::CommitLayer(const cv::Mat& layer, const std::vector<int>* rows) {
  const uint8_t* px = layer.ptr<uint8_t>(0);
  if (arrangement_ == StackArrangement::kCircularMean) {
    UpdateRunningSum(px, nullptr, n_, sum16_.data());
  } else if (arrangement_ == StackArrangement::kAccumulation) {
    AEROSTACK_CHECK_MSG(layers_added_ < (1LL << 24), "accumulation image would overflow");
    for (size_t i = 0; i < n_; ++i) sum32_[i] += px[i];
  }
  if (rows != nullptr) {
    CountOutside(rows->data(), +1);
    ++partial_layers_;
  }
  if (circular()) {
    const size_t slot = static_cast<size_t>(next_slot_);
    slot_all_inside_[slot] = rows == nullptr ? 1 : 0;
    if (rows != nullptr) {
      std::copy(rows->begin(), rows->end(), slot_rows_.begin() + 2 * length_ * slot);
    }
    next_slot_ = (next_slot_ + 1) % height_;
  }
  ++layers_added_;
}

void ImageStack::AddLayer(const cv::Mat& gray, const Affine2& image_from_stack) {
  AEROSTACK_CHECK(gray.type() == CV_8UC1 && !gray.empty());
  cv::Mat target = PrepareNextLayer();
  const bool all_inside = SampleUpright(gray, image_from_stack, &target, &sample_rows_);
  CommitLayer(target, all_inside ? nullptr : &sample_rows_);
}

void ImageStack::AddUprightLayer(const cv::Mat& layer, const cv::Mat& in_frame) {
  AEROSTACK_CHECK(layer.type() == CV_8UC1 && layer.cols == width_ && layer.rows == length_);
  AEROSTACK_CHECK(in_frame.empty() ||
                  (in_frame.type() == CV_8UC1 && in_frame.size() == layer.size()));
  cv::Mat target = PrepareNextLayer();
  layer.copyTo(target);
  if (in_frame.empty()) {
    CommitLayer(target, nullptr);
    return;
  }
  std::vector<int> rows(2 * static_cast<size_t>(length_));
  for (int v = 0; v < length_; ++v) {
    const uint8_t* m = in_frame.ptr<uint8_t>(v);
    int lo = 0;
    while (lo < width_ && m[lo] == 0) ++lo;
    int hi = lo;
    while (hi < width_ && m[hi] != 0) ++hi;
    for (int u = hi; u < width_; ++u) {
      AEROSTACK_CHECK_MSG(m[u] == 0, "in_frame rows must be one run of inside pixels");
    }
    if (lo == hi) lo = hi = width_;
    rows[2 * v] = lo;
    rows[2 * v + 1] = hi;
  }
  CommitLayer(target, &rows);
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
      } else {
        const SimdWidth simd =
            kernel_ == MedianKernel::kAutoBaseline ? SimdWidth::kBaseline : BestSimdWidth();
        if (kernel_ != MedianKernel::kBitwise && median_state_ok_ &&
            stacked_at_ + 1 == layers_added_) {
          TemporalMedianIncremental(ring_base_, h, n_, slot_stride_, median_state_.data(), simd);
        } else {
          TemporalMedianBitwise(ring_base_, h, n_, slot_stride_, median_state_.data(), simd);
        }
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
  valid_at_ = layers_added_;
  if (partial_layers_ == 0) {
    // Every stacked layer was inside: one shared all-valid mask.
    if (all_valid_.empty()) all_valid_ = cv::Mat(length_, width_, CV_8UC1, cv::Scalar(255));
    valid_ = all_valid_;
    return valid_;
  }
  if (valid_.data == all_valid_.data) valid_.release();
  cv::Mat& out = Writable(&valid_);
  uint8_t* dst = out.ptr<uint8_t>(0);
  // 2 (h - outside) > h, i.e. outside <= (h - 1) / 2; a loop over locals
  // only (a uint8 store could alias n_), which the compiler vectorises.
  const uint32_t max_outside = (static_cast<uint32_t>(height()) - 1) / 2;
  const uint32_t* outside = outside_count_.data();
  const size_t n = n_;
  for (size_t i = 0; i < n; ++i) dst[i] = outside[i] <= max_outside ? 255 : 0;
  return valid_;
}

size_t ImageStack::memory_bytes() const {
  return ring_.capacity() + slot_all_inside_.capacity() + 2 * slot_rows_.capacity() +
         2 * sum16_.capacity() + 4 * sum32_.capacity() + 4 * outside_count_.capacity() +
         median_state_.capacity() + layer_.total() + stacked_.total() + valid_.total() +
         all_valid_.total();
}

}  // namespace aerostack
