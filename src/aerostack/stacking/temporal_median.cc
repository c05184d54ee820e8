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
// Plain loops keep the per-tile accumulators in memory (GCC does not promote
// arrays to registers), so the main kernels use the compilers' portable
// vector types: 16 uint8 lanes, compiled to SSE2/SSE4 (or NEON), no
// intrinsics. The plain kernels above handle the tail and other compilers.
using U8x16 = uint8_t __attribute__((vector_size(16)));
using I8x16 = int8_t __attribute__((vector_size(16)));

inline U8x16 Load(const uint8_t* p) {
  U8x16 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline void Store(uint8_t* p, U8x16 v) { std::memcpy(p, &v, sizeof(v)); }
inline U8x16 Splat(uint8_t v) { return U8x16{} + v; }
inline U8x16 Max(U8x16 a, U8x16 b) { return a > b ? a : b; }

// Pixels per step: 2 vectors; the accumulators (12 registers) stay in
// registers across the layer loop. Signed compares after flipping the sign
// bit are one instruction each on SSE.
constexpr size_t kVectors = 2;
constexpr size_t kStep = 16 * kVectors;

// Returns the number of pixels done (a multiple of kStep).
size_t IncrementalVector(const uint8_t* layers, int count, size_t n, size_t stride,
                         uint8_t* median) {
  const U8x16 k = Splat(static_cast<uint8_t>(LowerMedianRank(count)));
  const U8x16 total = Splat(static_cast<uint8_t>(count));
  const U8x16 flip = Splat(0x80);
  size_t t0 = 0;
  for (; t0 + kStep <= n; t0 += kStep) {
    U8x16 m[kVectors], pred[kVectors], inv_succ[kVectors];
    I8x16 m_s[kVectors];
    U8x16 lt[kVectors], gt[kVectors];  // unsigned: counts up to 255 wrap, not overflow
    for (size_t j = 0; j < kVectors; ++j) {
      m[j] = Load(median + t0 + 16 * j);
      m_s[j] = reinterpret_cast<I8x16>(m[j] ^ flip);
      lt[j] = gt[j] = U8x16{};
      pred[j] = inv_succ[j] = U8x16{};
    }
    const uint8_t* layer = layers + t0;
    for (int l = 0; l < count; ++l, layer += stride) {
      for (size_t j = 0; j < kVectors; ++j) {
        const U8x16 x = Load(layer + 16 * j);
        const I8x16 x_s = reinterpret_cast<I8x16>(x ^ flip);
        const I8x16 below = x_s < m_s[j];  // -1 where x < m
        const I8x16 above = x_s > m_s[j];
        lt[j] -= reinterpret_cast<U8x16>(below);
        gt[j] -= reinterpret_cast<U8x16>(above);
        pred[j] = Max(pred[j], x & reinterpret_cast<U8x16>(below));
        inv_succ[j] = Max(inv_succ[j], ~x & reinterpret_cast<U8x16>(above));  // 255 - min{x > m}
      }
    }
    for (size_t j = 0; j < kVectors; ++j) {
      const U8x16 lt_u = lt[j];
      const U8x16 le_u = total - gt[j];
      const U8x16 result = k < lt_u ? pred[j] : (k >= le_u ? ~inv_succ[j] : m[j]);
      Store(median + t0 + 16 * j, result);
    }
  }
  return t0;
}

size_t BitwiseVector(const uint8_t* layers, int count, size_t n, size_t stride, uint8_t* median) {
  constexpr size_t kBitVectors = 4;  // 3 x 4 registers
  constexpr size_t kBitStep = 16 * kBitVectors;
  const U8x16 k = Splat(static_cast<uint8_t>(LowerMedianRank(count)));
  const U8x16 flip = Splat(0x80);
  size_t t0 = 0;
  for (; t0 + kBitStep <= n; t0 += kBitStep) {
    U8x16 prefix[kBitVectors] = {};
    for (int b = 7; b >= 0; --b) {
      const uint8_t bit = static_cast<uint8_t>(1u << b);
      U8x16 cand[kBitVectors];
      I8x16 cand_s[kBitVectors];
      U8x16 below[kBitVectors];
      for (size_t j = 0; j < kBitVectors; ++j) {
        cand[j] = prefix[j] | bit;
        cand_s[j] = reinterpret_cast<I8x16>(cand[j] ^ flip);
        below[j] = U8x16{};
      }
      const uint8_t* layer = layers + t0;
      for (int l = 0; l < count; ++l, layer += stride) {
        for (size_t j = 0; j < kBitVectors; ++j) {
          below[j] -= reinterpret_cast<U8x16>(reinterpret_cast<I8x16>(Load(layer + 16 * j) ^ flip) <
                                              cand_s[j]);
        }
      }
      for (size_t j = 0; j < kBitVectors; ++j) {
        prefix[j] = below[j] <= k ? cand[j] : prefix[j];
      }
    }
    for (size_t j = 0; j < kBitVectors; ++j) Store(median + t0 + 16 * j, prefix[j]);
  }
  return t0;
}
#endif

}  // namespace

void TemporalMedianBitwise(const uint8_t* layers, int count, size_t n, size_t stride,
                           uint8_t* median) {
  CheckArguments(layers, count, median);
  size_t done = 0;
#ifdef AEROSTACK_VECTOR_KERNELS
  done = BitwiseVector(layers, count, n, stride, median);
#endif
  if (done < n) BitwisePlain(layers + done, count, n - done, stride, median + done);
}

void TemporalMedianIncremental(const uint8_t* layers, int count, size_t n, size_t stride,
                               uint8_t* median) {
  CheckArguments(layers, count, median);
  size_t done = 0;
#ifdef AEROSTACK_VECTOR_KERNELS
  done = IncrementalVector(layers, count, n, stride, median);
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
