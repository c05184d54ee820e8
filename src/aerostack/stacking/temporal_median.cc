#include "aerostack/stacking/temporal_median.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "aerostack/util/error.h"

namespace aerostack {

namespace {

// Pixels per tile of the plain kernels (remainders and compilers without
// vector types): the layers of a tile (50 x 64 bytes) stay in L1 across the 8
// bitwise passes. Measured best among 16...512 for plain loops.
constexpr size_t kTile = 64;

void CheckArguments(const uint8_t* layers, int count, uint8_t* median) {
  AEROSTACK_CHECK(layers != nullptr && median != nullptr);
  AEROSTACK_CHECK_MSG(count >= 1 && count <= 255, "layer count must be in [1, 255]");
}

// 0xFF if `c`, else 0.
inline uint8_t Mask(bool c) { return static_cast<uint8_t>(-static_cast<int>(c)); }

void BitwisePlain(const uint8_t* layers, int count, size_t n, size_t stride, uint8_t* median) {
  const uint8_t k = static_cast<uint8_t>(LowerMedianRank(count));
  alignas(64) uint8_t prefix[kTile];
  alignas(64) uint8_t cand[kTile];
  alignas(64) uint8_t below[kTile];
  alignas(64) uint8_t x[kTile];
  for (size_t t0 = 0; t0 < n; t0 += kTile) {
    const size_t len = std::min(kTile, n - t0);
    std::memset(prefix, 0, sizeof(prefix));
    for (int b = 7; b >= 0; --b) {
      const uint8_t bit = static_cast<uint8_t>(1u << b);
      for (size_t i = 0; i < kTile; ++i) cand[i] = prefix[i] | bit;
      std::memset(below, 0, sizeof(below));
      for (int l = 0; l < count; ++l) {
        const uint8_t* layer = layers + static_cast<size_t>(l) * stride + t0;
        if (len == kTile) {
          for (size_t i = 0; i < kTile; ++i)
            below[i] = static_cast<uint8_t>(below[i] - Mask(layer[i] < cand[i]));
        } else {
          std::memset(x, 255, sizeof(x));
          std::memcpy(x, layer, len);
          for (size_t i = 0; i < kTile; ++i)
            below[i] = static_cast<uint8_t>(below[i] - Mask(x[i] < cand[i]));
        }
      }
      for (size_t i = 0; i < kTile; ++i) prefix[i] = below[i] <= k ? cand[i] : prefix[i];
    }
    std::memcpy(median + t0, prefix, len);
  }
}

void IncrementalPlain(const uint8_t* layers, int count, size_t n, size_t stride, uint8_t* median) {
  const uint8_t k = static_cast<uint8_t>(LowerMedianRank(count));
  alignas(64) uint8_t m[kTile];
  alignas(64) uint8_t lt[kTile];    // #{x < m}
  alignas(64) uint8_t le[kTile];    // #{x <= m}
  alignas(64) uint8_t pred[kTile];  // max{x < m}, 0 if none
  alignas(64) uint8_t succ[kTile];  // min{x > m}, 255 if none
  alignas(64) uint8_t x[kTile];
  for (size_t t0 = 0; t0 < n; t0 += kTile) {
    const size_t len = std::min(kTile, n - t0);
    std::memset(m, 0, sizeof(m));
    std::memcpy(m, median + t0, len);
    std::memset(lt, 0, sizeof(lt));
    std::memset(le, 0, sizeof(le));
    std::memset(pred, 0, sizeof(pred));
    std::memset(succ, 255, sizeof(succ));
    for (int l = 0; l < count; ++l) {
      const uint8_t* layer = layers + static_cast<size_t>(l) * stride + t0;
      if (len < kTile) {
        std::memset(x, 0, sizeof(x));
        std::memcpy(x, layer, len);
        layer = x;
      }
      for (size_t i = 0; i < kTile; ++i) {
        const uint8_t xi = layer[i];
        const uint8_t below = Mask(xi < m[i]);
        const uint8_t upto = Mask(xi <= m[i]);
        lt[i] = static_cast<uint8_t>(lt[i] - below);
        le[i] = static_cast<uint8_t>(le[i] - upto);
        pred[i] = std::max(pred[i], static_cast<uint8_t>(xi & below));
        succ[i] = std::min(succ[i], static_cast<uint8_t>(xi | upto));
      }
    }
    for (size_t i = 0; i < len; ++i) {
      median[t0 + i] = k < lt[i] ? pred[i] : (k >= le[i] ? succ[i] : m[i]);
    }
  }
}

#if defined(__GNUC__) || defined(__clang__)
#define AEROSTACK_VECTOR_KERNELS 1
#if defined(__x86_64__) || defined(__i386__)
#define AEROSTACK_AVX2_KERNELS 1
#endif
// Plain loops keep the per-tile accumulators in memory (GCC does not promote
// arrays to registers), so the main kernels use the compilers' portable
// vector types, no intrinsics: 16 uint8 lanes (SSE / NEON) and, on x86, 32
// lanes compiled for AVX2 in functions of their own, picked at run time. The
// plain kernels above handle the tail and other compilers.
template <int kBytes>
struct Vec;
template <>
struct Vec<16> {
  using U = uint8_t __attribute__((vector_size(16)));
  using I = int8_t __attribute__((vector_size(16)));
};
template <>
struct Vec<32> {
  using U = uint8_t __attribute__((vector_size(32)));
  using I = int8_t __attribute__((vector_size(32)));
};

// Bytes ahead of the current position that the layer loops prefetch in every
// layer. The kernels walk `count` layers ~n bytes apart in lock step, more
// streams than the hardware prefetcher follows; without this the one-pass
// kernel ran 2.5x slower on 20 stacks (30 MB) than on one stack in cache.
// Measured 256 < 384 < 512 < 1024 (ms) with 20 stacks of 100x300, H = 50.
constexpr size_t kPrefetchBytes = 256;

// One pass of TemporalMedianIncremental over `kVectors` vectors of kBytes
// pixels per step; returns the number of pixels done (a multiple of the
// step). Signed compares after flipping the sign bit are one instruction
// each on x86; the accumulators (6 per vector) stay in registers.
template <int kBytes, int kVectors>
__attribute__((always_inline)) inline size_t IncrementalVector(const uint8_t* layers, int count,
                                                               size_t n, size_t stride,
                                                               uint8_t* median) {
  using U = typename Vec<kBytes>::U;
  using I = typename Vec<kBytes>::I;
  constexpr size_t kStep = static_cast<size_t>(kBytes) * kVectors;
  const U k = U{} + static_cast<uint8_t>(LowerMedianRank(count));
  const U total = U{} + static_cast<uint8_t>(count);
  const U flip = U{} + static_cast<uint8_t>(0x80);
  size_t t0 = 0;
  for (; t0 + kStep <= n; t0 += kStep) {
    U m[kVectors], pred[kVectors], inv_succ[kVectors];
    I m_s[kVectors];
    U lt[kVectors], gt[kVectors];  // unsigned: counts up to 255 wrap, not overflow
    for (int j = 0; j < kVectors; ++j) {
      std::memcpy(&m[j], median + t0 + kBytes * j, kBytes);
      m_s[j] = reinterpret_cast<I>(m[j] ^ flip);
      lt[j] = gt[j] = U{};
      pred[j] = inv_succ[j] = U{};
    }
    const uint8_t* layer = layers + t0;
    for (int l = 0; l < count; ++l, layer += stride) {
      __builtin_prefetch(layer + kPrefetchBytes);
      for (int j = 0; j < kVectors; ++j) {
        U x;
        std::memcpy(&x, layer + kBytes * j, kBytes);
        const I x_s = reinterpret_cast<I>(x ^ flip);
        const U below = reinterpret_cast<U>(x_s < m_s[j]);  // 255 where x < m
        const U above = reinterpret_cast<U>(x_s > m_s[j]);
        lt[j] -= below;
        gt[j] -= above;
        const U p = x & below;
        const U s = ~x & above;  // 255 - x where x > m
        pred[j] = pred[j] > p ? pred[j] : p;
        inv_succ[j] = inv_succ[j] > s ? inv_succ[j] : s;  // 255 - min{x > m}
      }
    }
    for (int j = 0; j < kVectors; ++j) {
      const U le = total - gt[j];
      const U result = k < lt[j] ? pred[j] : (k >= le ? ~inv_succ[j] : m[j]);
      std::memcpy(median + t0 + kBytes * j, &result, kBytes);
    }
  }
  return t0;
}

// The 8 passes of TemporalMedianBitwise over kVectors x kBytes pixels per
// step (their layers stay in L1 across the passes).
template <int kBytes, int kVectors>
__attribute__((always_inline)) inline size_t BitwiseVector(const uint8_t* layers, int count,
                                                           size_t n, size_t stride,
                                                           uint8_t* median) {
  using U = typename Vec<kBytes>::U;
  using I = typename Vec<kBytes>::I;
  constexpr size_t kStep = static_cast<size_t>(kBytes) * kVectors;
  const U k = U{} + static_cast<uint8_t>(LowerMedianRank(count));
  const U flip = U{} + static_cast<uint8_t>(0x80);
  size_t t0 = 0;
  for (; t0 + kStep <= n; t0 += kStep) {
    U prefix[kVectors];
    for (int j = 0; j < kVectors; ++j) prefix[j] = U{};
    for (int b = 7; b >= 0; --b) {
      const uint8_t bit = static_cast<uint8_t>(1u << b);
      U cand[kVectors], below[kVectors];
      I cand_s[kVectors];
      for (int j = 0; j < kVectors; ++j) {
        cand[j] = prefix[j] | bit;
        cand_s[j] = reinterpret_cast<I>(cand[j] ^ flip);
        below[j] = U{};
      }
      const uint8_t* layer = layers + t0;
      for (int l = 0; l < count; ++l, layer += stride) {
        if (b == 7) __builtin_prefetch(layer + kPrefetchBytes);
        for (int j = 0; j < kVectors; ++j) {
          U x;
          std::memcpy(&x, layer + kBytes * j, kBytes);
          below[j] -= reinterpret_cast<U>(reinterpret_cast<I>(x ^ flip) < cand_s[j]);
        }
      }
      for (int j = 0; j < kVectors; ++j) prefix[j] = below[j] <= k ? cand[j] : prefix[j];
    }
    for (int j = 0; j < kVectors; ++j) std::memcpy(median + t0 + kBytes * j, &prefix[j], kBytes);
  }
  return t0;
}

size_t IncrementalBaseline(const uint8_t* layers, int count, size_t n, size_t stride,
                           uint8_t* median) {
  return IncrementalVector<16, 2>(layers, count, n, stride, median);
}
size_t BitwiseBaseline(const uint8_t* layers, int count, size_t n, size_t stride,
                       uint8_t* median) {
  return BitwiseVector<16, 4>(layers, count, n, stride, median);
}

#ifdef AEROSTACK_AVX2_KERNELS
__attribute__((target("avx2"))) size_t IncrementalAvx2(const uint8_t* layers, int count, size_t n,
                                                       size_t stride, uint8_t* median) {
  return IncrementalVector<32, 2>(layers, count, n, stride, median);
}
__attribute__((target("avx2"))) size_t BitwiseAvx2(const uint8_t* layers, int count, size_t n,
                                                   size_t stride, uint8_t* median) {
  return BitwiseVector<32, 2>(layers, count, n, stride, median);
}
#endif
#endif

void CheckSimd(SimdWidth simd) {
  AEROSTACK_CHECK_MSG(simd == SimdWidth::kBaseline || BestSimdWidth() == SimdWidth::kAvx2,
                      "this CPU (or build) has no AVX2 median kernels");
}

}  // namespace

SimdWidth BestSimdWidth() {
#ifdef AEROSTACK_AVX2_KERNELS
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return SimdWidth::kAvx2;
#endif
  return SimdWidth::kBaseline;
}

const char* ToString(SimdWidth simd) {
  return simd == SimdWidth::kAvx2 ? "avx2" : "baseline";
}

void TemporalMedianBitwise(const uint8_t* layers, int count, size_t n, size_t stride,
                           uint8_t* median, SimdWidth simd) {
  CheckArguments(layers, count, median);
  CheckSimd(simd);
  size_t done = 0;
#ifdef AEROSTACK_AVX2_KERNELS
  if (simd == SimdWidth::kAvx2) done = BitwiseAvx2(layers, count, n, stride, median);
#endif
#ifdef AEROSTACK_VECTOR_KERNELS
  done += BitwiseBaseline(layers + done, count, n - done, stride, median + done);
#endif
  if (done < n) BitwisePlain(layers + done, count, n - done, stride, median + done);
}

void TemporalMedianIncremental(const uint8_t* layers, int count, size_t n, size_t stride,
                               uint8_t* median, SimdWidth simd) {
  CheckArguments(layers, count, median);
  CheckSimd(simd);
  size_t done = 0;
#ifdef AEROSTACK_AVX2_KERNELS
  if (simd == SimdWidth::kAvx2) done = IncrementalAvx2(layers, count, n, stride, median);
#endif
#ifdef AEROSTACK_VECTOR_KERNELS
  done += IncrementalBaseline(layers + done, count, n - done, stride, median + done);
#endif
  if (done < n) IncrementalPlain(layers + done, count, n - done, stride, median + done);
}

void TemporalMedianNaive(const uint8_t* layers, int count, size_t n, size_t stride,
                         uint8_t* median) {
  CheckArguments(layers, count, median);
  const int k = LowerMedianRank(count);
  std::vector<uint8_t> values(static_cast<size_t>(count));
  for (size_t i = 0; i < n; ++i) {
    for (int l = 0; l < count; ++l) values[l] = layers[static_cast<size_t>(l) * stride + i];
    std::nth_element(values.begin(), values.begin() + k, values.end());
    median[i] = values[k];
  }
}

void UpdateRunningSum(const uint8_t* added, const uint8_t* removed, size_t n, uint16_t* sum) {
  if (removed != nullptr) {
    for (size_t i = 0; i < n; ++i) {
      sum[i] = static_cast<uint16_t>(sum[i] + added[i] - removed[i]);
    }
  } else {
    for (size_t i = 0; i < n; ++i) sum[i] = static_cast<uint16_t>(sum[i] + added[i]);
  }
}

// floor((sum + count/2) / count) through a float reciprocal. The numerator is
// shifted by a further 1/2 so that the exact quotient is at least 1/(2 count)
// away from an integer; the float error (~255 * 2^-23) is far below that for
// count <= 255, which MeanFromSum(uint16) is used with (tested exhaustively).
void MeanFromSum(const uint16_t* sum, uint32_t count, size_t n, uint8_t* mean) {
  AEROSTACK_CHECK(count >= 1 && count <= 255);
  const float inv = 1.0f / static_cast<float>(count);
  const float offset = static_cast<float>(count / 2) + 0.5f;
  for (size_t i = 0; i < n; ++i) {
    const float q = (static_cast<float>(sum[i]) + offset) * inv;
    mean[i] = static_cast<uint8_t>(std::min(255.0f, q));
  }
}

void MeanFromSum(const uint32_t* sum, uint32_t count, size_t n, uint8_t* mean) {
  AEROSTACK_CHECK(count >= 1);
  const double inv = 1.0 / static_cast<double>(count);
  const double offset = static_cast<double>(count / 2) + 0.5;
  for (size_t i = 0; i < n; ++i) {
    const double q = (static_cast<double>(sum[i]) + offset) * inv;
    mean[i] = static_cast<uint8_t>(std::min(255.0, q));
  }
}

}  // namespace aerostack
