#include "aerostack/stacking/temporal_median.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "aerostack/util/error.h"

namespace aerostack {

namespace {

// Pixels per tile: with 50 layers a tile is 12.8 KB, so the 8 passes of the
// bitwise search read the layers from L1.
constexpr size_t kTile = 256;

void CheckArguments(const uint8_t* layers, int count, uint8_t* median) {
  AEROSTACK_CHECK(layers != nullptr && median != nullptr);
  AEROSTACK_CHECK_MSG(count >= 1 && count <= 255, "layer count must be in [1, 255]");
}

}  // namespace

void TemporalMedianBitwise(const uint8_t* layers, int count, size_t n, size_t stride,
                           uint8_t* median) {
  CheckArguments(layers, count, median);
  const uint8_t k = static_cast<uint8_t>(LowerMedianRank(count));
  alignas(32) uint8_t prefix[kTile];
  alignas(32) uint8_t cand[kTile];
  alignas(32) uint8_t below[kTile];
  for (size_t t0 = 0; t0 < n; t0 += kTile) {
    const size_t len = std::min(kTile, n - t0);
    std::memset(prefix, 0, sizeof(prefix));
    for (int b = 7; b >= 0; --b) {
      const uint8_t bit = static_cast<uint8_t>(1u << b);
      for (size_t i = 0; i < kTile; ++i) cand[i] = prefix[i] | bit;
      std::memset(below, 0, sizeof(below));
      int l = 0;
      for (; l + 2 <= count; l += 2) {
        const uint8_t* x0 = layers + static_cast<size_t>(l) * stride + t0;
        const uint8_t* x1 = x0 + stride;
        for (size_t i = 0; i < len; ++i) {
          below[i] = static_cast<uint8_t>(below[i] + (x0[i] < cand[i]) + (x1[i] < cand[i]));
        }
      }
      for (; l < count; ++l) {
        const uint8_t* x = layers + static_cast<size_t>(l) * stride + t0;
        for (size_t i = 0; i < len; ++i)
          below[i] = static_cast<uint8_t>(below[i] + (x[i] < cand[i]));
      }
      for (size_t i = 0; i < kTile; ++i) prefix[i] = below[i] <= k ? cand[i] : prefix[i];
    }
    std::memcpy(median + t0, prefix, len);
  }
}

void TemporalMedianIncremental(const uint8_t* layers, int count, size_t n, size_t stride,
                               uint8_t* median) {
  CheckArguments(layers, count, median);
  const uint8_t k = static_cast<uint8_t>(LowerMedianRank(count));
  alignas(32) uint8_t lt[kTile];
  alignas(32) uint8_t eq[kTile];
  alignas(32) uint8_t pred[kTile];
  alignas(32) uint8_t succ[kTile];
  for (size_t t0 = 0; t0 < n; t0 += kTile) {
    const size_t len = std::min(kTile, n - t0);
    uint8_t* m = median + t0;
    std::memset(lt, 0, sizeof(lt));
    std::memset(eq, 0, sizeof(eq));
    std::memset(pred, 0, sizeof(pred));
    std::memset(succ, 255, sizeof(succ));
    for (int l = 0; l < count; ++l) {
      const uint8_t* x = layers + static_cast<size_t>(l) * stride + t0;
      for (size_t i = 0; i < len; ++i) {
        const uint8_t xi = x[i];
        const uint8_t mi = m[i];
        lt[i] = static_cast<uint8_t>(lt[i] + (xi < mi));
        eq[i] = static_cast<uint8_t>(eq[i] + (xi == mi));
        const uint8_t below = xi < mi ? xi : 0;
        const uint8_t above = xi > mi ? xi : 255;
        pred[i] = std::max(pred[i], below);
        succ[i] = std::min(succ[i], above);
      }
    }
    for (size_t i = 0; i < len; ++i) {
      const uint8_t le = static_cast<uint8_t>(lt[i] + eq[i]);
      m[i] = k < lt[i] ? pred[i] : (k >= le ? succ[i] : m[i]);
    }
  }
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
