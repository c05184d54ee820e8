// Exact per-pixel temporal median (and mean) over a stack of uint8 layers
// (paper Sec. 4.4.2 and Eq. 2; METHOD.md item 6).
//
// Median convention: the LOWER median. With h layers the result at each pixel
// is the value of rank floor((h - 1) / 2) in ascending order (rank 24 of 50),
// i.e. exactly what std::nth_element(v, v + (h - 1) / 2, v + h) leaves at that
// position. We pick it over the numpy mean of the two middle values because
//  * it is always a grey value that occurs in the buffer (no new values),
//  * the single-pass incremental update below is only exact for one rank.
// The two conventions differ by at most half the gap between the two middle
// values, and only for even h.
//
// Layout: `count` layers of `n` pixels, layer i starting at layers + i*stride.
// The order of the layers does not matter (a circular buffer can be passed
// as is). count must be in [1, 255] (the counters are uint8).
//
// Kernels (all exact; the tests compare each with std::nth_element):
//  * TemporalMedianBitwise: binary search of the value bit by bit from the
//    MSB (8 passes), counting per pass the layers below the candidate:
//      prefix = 0
//      for b = 7..0: cand = prefix | 1<<b; if #{x < cand} <= k: prefix = cand
//    64 pixels at a time; their layers stay in L1 across the 8 passes.
//  * TemporalMedianIncremental: one pass. Precondition: `median` holds the
//    exact lower median of a buffer that differs from the current one by one
//    layer replaced (circular buffer full) or one layer appended (not full).
//    Then ranks move by at most one, so the new median is the old one m, the
//    largest value below it or the smallest value above it; one pass counts
//    #{x < m}, #{x > m} and finds those two neighbours (~11 SSE instructions
//    per 16 pixels and layer, about 4x fewer than the bitwise kernel).
//    Proof sketch (full buffer, rank k, c_lt/c_le = #{x < m}/#{x <= m}): before
//    the change c_lt <= k < c_le; one replacement changes each count by at most
//    one, so k < c_lt' implies c_lt' = k + 1 (rank k is the largest value
//    below m) and k >= c_le' implies c_le' = k (rank k is the smallest value
//    above m). Appending one layer moves k by 0 or 1 with the same bounds.
//  * TemporalMedianNaive: std::nth_element per pixel (test oracle, bench
//    baseline).
// SIMD: the two fast kernels use the GCC/Clang portable vector types (no
// intrinsics) so that their accumulators stay in registers, which GCC does
// not do for plain per-tile arrays (measured 1.5-2x slower): 16 uint8 lanes
// in the build's baseline (SSE4.2 / NEON) and, on x86 CPUs that have it, 32
// lanes compiled for AVX2 in separate functions chosen at run time
// (SimdWidth; about 2x faster per byte). Each layer loop prefetches 256
// bytes ahead in every layer: the kernels walk `count` layers in lock step,
// more streams than the hardware prefetcher tracks (2.5x slower without).
// With both, the one-pass kernel takes ~0.85 ms for 20 stacks of 100x300 px
// and H = 50, about a plain read of the 30 MB of layers, so per-pixel
// histogram or sorted-buffer states (16-64 bytes per pixel, read and written
// every frame) would not be faster. Plain uint8 loops handle the pixels left
// over (n not a multiple of 64/32) and compilers without vector types. For
// speed, layers should start on 64-byte boundaries (ImageStack pads them).
#pragma once

#include <cstddef>
#include <cstdint>

namespace aerostack {

// Rank of the lower median of `count` values.
inline int LowerMedianRank(int count) { return (count - 1) / 2; }

// Vector width of the fast kernels (here and in SampleUpright): kBaseline =
// 16-byte vectors of the build's instruction set, kAvx2 = 32-byte AVX2
// vectors (x86 only, needs a CPU with AVX2). The result is the same;
// kBaseline exists for tests and benchmarks.
enum class SimdWidth { kBaseline, kAvx2 };
const char* ToString(SimdWidth simd);  // "baseline", "avx2"
// kAvx2 where this build and CPU support it, else kBaseline.
SimdWidth BestSimdWidth();

// Asking for kAvx2 where BestSimdWidth() is kBaseline throws.
void TemporalMedianBitwise(const uint8_t* layers, int count, size_t n, size_t stride,
                           uint8_t* median, SimdWidth simd = BestSimdWidth());
void TemporalMedianIncremental(const uint8_t* layers, int count, size_t n, size_t stride,
                               uint8_t* median, SimdWidth simd = BestSimdWidth());
void TemporalMedianNaive(const uint8_t* layers, int count, size_t n, size_t stride,
                         uint8_t* median);

// Per-pixel running sum of the layers for the circular-buffer mean: adds
// `added` and, if non-null, subtracts `removed`.
void UpdateRunningSum(const uint8_t* added, const uint8_t* removed, size_t n, uint16_t* sum);
// mean = floor(sum / count + 1/2) (round half up), for sums of at most 255
// per layer; count in [1, 2^31).
void MeanFromSum(const uint16_t* sum, uint32_t count, size_t n, uint8_t* mean);
void MeanFromSum(const uint32_t* sum, uint32_t count, size_t n, uint8_t* mean);

}  // namespace aerostack
