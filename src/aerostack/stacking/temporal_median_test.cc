#include "aerostack/stacking/temporal_median.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace aerostack {
namespace {

// Oracle written out here: std::nth_element at rank (h - 1) / 2 per pixel.
std::vector<uint8_t> OracleMedian(const std::vector<uint8_t>& layers, int count, size_t n,
                                  size_t stride) {
  std::vector<uint8_t> out(n);
  std::vector<uint8_t> v(static_cast<size_t>(count));
  for (size_t i = 0; i < n; ++i) {
    for (int l = 0; l < count; ++l) v[l] = layers[l * stride + i];
    std::nth_element(v.begin(), v.begin() + (count - 1) / 2, v.end());
    out[i] = v[(count - 1) / 2];
  }
  return out;
}

// The vector widths this CPU runs: the baseline and, where present, AVX2.
std::vector<SimdWidth> SimdVariants() {
  std::vector<SimdWidth> v = {SimdWidth::kBaseline};
  if (BestSimdWidth() != SimdWidth::kBaseline) v.push_back(BestSimdWidth());
  return v;
}

enum class Pattern { kUniform, kAllEqual, kTwoValues, kExtremes, kNarrow, kSorted };

uint8_t Draw(Pattern p, std::mt19937* rng, size_t pixel, int layer) {
  std::uniform_int_distribution<int> byte(0, 255), coin(0, 1), narrow(120, 124);
  switch (p) {
    case Pattern::kUniform:
      return static_cast<uint8_t>(byte(*rng));
    case Pattern::kAllEqual:
      return static_cast<uint8_t>(pixel % 256);
    case Pattern::kTwoValues:
      return coin(*rng) ? 200 : 37;
    case Pattern::kExtremes:
      return coin(*rng) ? 255 : 0;
    case Pattern::kNarrow:
      return static_cast<uint8_t>(narrow(*rng));
    case Pattern::kSorted:
      return static_cast<uint8_t>((layer * 5 + pixel) % 256);
  }
  return 0;
}

class MedianPatternTest : public ::testing::TestWithParam<Pattern> {};

TEST_P(MedianPatternTest, BitwiseAndNaiveEqualNthElementForEveryCount) {
  const unsigned seed = 1234u + static_cast<unsigned>(GetParam());
  std::mt19937 rng(seed);
  // Sizes below, at and above the vector steps (32/64/128 px) and tails
  // for each kernel (AVX2, then 16-byte vectors, then plain loops).
  for (size_t n : {size_t{1}, size_t{63}, size_t{160}, size_t{777}}) {
    const size_t stride = n + 13;
    for (int count : {1, 2, 3, 4, 7, 24, 25, 49, 50, 51, 64, 255}) {
      std::vector<uint8_t> layers(stride * count, 99);
      for (int l = 0; l < count; ++l) {
        for (size_t i = 0; i < n; ++i) layers[l * stride + i] = Draw(GetParam(), &rng, i, l);
      }
      const std::vector<uint8_t> expected = OracleMedian(layers, count, n, stride);
      std::vector<uint8_t> naive(n, 2);
      TemporalMedianNaive(layers.data(), count, n, stride, naive.data());
      EXPECT_EQ(naive, expected) << "count " << count << " seed " << seed;
      for (SimdWidth simd : SimdVariants()) {
        std::vector<uint8_t> bitwise(n, 1);
        TemporalMedianBitwise(layers.data(), count, n, stride, bitwise.data(), simd);
        EXPECT_EQ(bitwise, expected)
            << "count " << count << " n " << n << " " << ToString(simd) << " seed " << seed;
      }
    }
  }
}

// A circular buffer filled layer by layer past its size, the incremental
// kernel fed its own previous result each time.
TEST_P(MedianPatternTest, IncrementalFollowsACircularBufferExactly) {
  const unsigned seed = 99u + static_cast<unsigned>(GetParam());
  std::mt19937 rng(seed);
  for (SimdWidth simd : SimdVariants()) {
    for (size_t n : {size_t{31}, size_t{600}}) {
      for (int H : {1, 2, 5, 50, 255}) {
        if (H == 255 && n > 100) continue;  // the oracle is slow
        std::vector<uint8_t> ring(n * H, 0);
        std::vector<uint8_t> incremental(n, 0);
        for (int t = 0; t < 3 * H + 7; ++t) {
          const int slot = t % H;
          for (size_t i = 0; i < n; ++i) ring[slot * n + i] = Draw(GetParam(), &rng, i, t);
          const int count = std::min(t + 1, H);
          if (t == 0) {
            TemporalMedianBitwise(ring.data(), count, n, n, incremental.data(), simd);
          } else {
            TemporalMedianIncremental(ring.data(), count, n, n, incremental.data(), simd);
          }
          ASSERT_EQ(incremental, OracleMedian(ring, count, n, n))
              << "H " << H << " t " << t << " " << ToString(simd) << " seed " << seed;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Patterns, MedianPatternTest,
                         ::testing::Values(Pattern::kUniform, Pattern::kAllEqual,
                                           Pattern::kTwoValues, Pattern::kExtremes,
                                           Pattern::kNarrow, Pattern::kSorted));

TEST(TemporalMedianTest, LowerMedianRankOfEvenAndOddCounts) {
  EXPECT_EQ(LowerMedianRank(1), 0);
  EXPECT_EQ(LowerMedianRank(2), 0);
  EXPECT_EQ(LowerMedianRank(3), 1);
  EXPECT_EQ(LowerMedianRank(50), 24);
  // Even count: the lower of the two middle values, not their mean.
  const uint8_t layers[4] = {10, 40, 20, 30};
  uint8_t median = 0;
  TemporalMedianBitwise(layers, 4, 1, 1, &median);
  EXPECT_EQ(median, 20);
}

TEST(TemporalMedianTest, IncrementalRecoversFromAnAdversarialJump) {
  // Every pixel's buffer changes from all 0 to 0/255 half and half, one layer
  // at a time; ranks move by one per step at every pixel.
  for (SimdWidth simd : SimdVariants()) {
    for (int H : {6, 50}) {
      const size_t n = 300;
      std::vector<uint8_t> ring(n * H, 0);
      std::vector<uint8_t> median(n, 0);
      TemporalMedianBitwise(ring.data(), H, n, n, median.data(), simd);
      for (int t = 0; t < 2 * H; ++t) {
        const int slot = t % H;
        for (size_t i = 0; i < n; ++i) ring[slot * n + i] = (t + i) % 2 ? 255 : 0;
        TemporalMedianIncremental(ring.data(), H, n, n, median.data(), simd);
        ASSERT_EQ(median, OracleMedian(ring, H, n, n))
            << "H " << H << " t " << t << " " << ToString(simd);
      }
    }
  }
}

TEST(TemporalMedianTest, IncrementalOnAStackSizedRingWithPaddedUnalignedSlots) {
  // 100x300 px, H = 50 as in the paper, slots padded to 64 bytes but the
  // ring starting 1 byte past an alignment boundary; the buffer fills, wraps
  // and each new value is the current median -1, +0 or +1 (3 in 4) or a
  // random byte, so the median stays, steps down and steps up at many pixels.
  const size_t n = 30000, stride = 30016;
  const int H = 50;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255), step(-1, 1), kind(0, 3);
  std::vector<uint8_t> storage(stride * H + 1, 0);
  uint8_t* ring = storage.data() + 1;
  std::vector<uint8_t> incremental(n, 0), baseline(n, 0);
  for (int t = 0; t < H + 12; ++t) {
    uint8_t* slot = ring + static_cast<size_t>(t % H) * stride;
    for (size_t i = 0; i < n; ++i) {
      const int r = kind(rng);
      slot[i] = static_cast<uint8_t>(
          r == 0 ? byte(rng) : std::clamp(incremental[i] + step(rng), 0, 255));
    }
    const int count = std::min(t + 1, H);
    if (t == 0) {
      TemporalMedianBitwise(ring, count, n, stride, incremental.data());
      TemporalMedianBitwise(ring, count, n, stride, baseline.data(), SimdWidth::kBaseline);
    } else {
      TemporalMedianIncremental(ring, count, n, stride, incremental.data());
      TemporalMedianIncremental(ring, count, n, stride, baseline.data(), SimdWidth::kBaseline);
    }
    if (t % 10 == 0 || t >= H - 1) {
      std::vector<uint8_t> layers(ring, ring + stride * static_cast<size_t>(count));
      const std::vector<uint8_t> expected = OracleMedian(layers, count, n, stride);
      ASSERT_EQ(incremental, expected) << "t " << t << " " << ToString(BestSimdWidth());
      ASSERT_EQ(baseline, expected) << "t " << t;
    }
  }
}

TEST(TemporalMedianTest, AvxIsRejectedWhereTheCpuHasNone) {
  if (BestSimdWidth() == SimdWidth::kAvx2) GTEST_SKIP() << "this CPU runs AVX2";
  uint8_t layer = 3, median = 0;
  EXPECT_ANY_THROW(TemporalMedianIncremental(&layer, 1, 1, 1, &median, SimdWidth::kAvx2));
}

TEST(TemporalMeanTest, RunningSumMeanIsRoundHalfUpForAllSums) {
  std::vector<uint16_t> sums;
  std::vector<uint8_t> means;
  for (uint32_t count = 1; count <= 255; ++count) {
    const uint32_t max_sum = 255 * count;
    sums.resize(max_sum + 1);
    means.resize(max_sum + 1);
    for (uint32_t s = 0; s <= max_sum; ++s) sums[s] = static_cast<uint16_t>(s);
    MeanFromSum(sums.data(), count, sums.size(), means.data());
    for (uint32_t s = 0; s <= max_sum; ++s) {
      ASSERT_EQ(means[s], (s + count / 2) / count) << "sum " << s << " count " << count;
    }
  }
}

TEST(TemporalMeanTest, AccumulationMeanIsRoundHalfUp) {
  std::mt19937 rng(5);
  std::vector<uint32_t> sums(1000);
  std::vector<uint8_t> means(1000);
  for (uint32_t count : {1u, 2u, 3u, 50u, 1000u, 45000u, 1u << 20}) {
    std::uniform_int_distribution<uint32_t> dist(0, 255 * count);
    for (auto& s : sums) s = dist(rng);
    sums[0] = 0;
    sums[1] = 255 * count;
    sums[2] = count / 2;  // exactly half: rounds up
    MeanFromSum(sums.data(), count, sums.size(), means.data());
    for (size_t i = 0; i < sums.size(); ++i) {
      ASSERT_EQ(means[i], (sums[i] + count / 2) / count) << "sum " << sums[i];
    }
  }
}

TEST(TemporalMeanTest, RunningSumAddsAndRemovesLayers) {
  const uint8_t a[3] = {255, 0, 7}, b[3] = {1, 255, 9};
  uint16_t sum[3] = {0, 0, 0};
  UpdateRunningSum(a, nullptr, 3, sum);
  UpdateRunningSum(b, nullptr, 3, sum);
  EXPECT_EQ(sum[0], 256);
  EXPECT_EQ(sum[1], 255);
  UpdateRunningSum(b, a, 3, sum);  // replace a by b
  EXPECT_EQ(sum[0], 2);
  EXPECT_EQ(sum[1], 510);
  EXPECT_EQ(sum[2], 18);
}

}  // namespace
}  // namespace aerostack
