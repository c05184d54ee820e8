#include "aerostack/io/frame_timing.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace aerostack {
namespace {

using ::testing::HasSubstr;

TEST(FrameRanges, AddCountAndFormat) {
  std::vector<FrameRange> r;
  for (int i : {3, 4, 5, 9, 11, 12}) AddToRanges(i, &r);
  EXPECT_EQ(r, (std::vector<FrameRange>{{3, 5}, {9, 9}, {11, 12}}));
  EXPECT_EQ(CountFrames(r), 6);
  EXPECT_EQ(FormatFrameRanges(r), "3-5, 9, 11-12");
  EXPECT_EQ(FormatFrameRanges(r, 2), "3-5, 9 and 1 more");
  EXPECT_EQ(FormatFrameRanges({}), "");
}

TEST(FrameTiming, ConstantRateIsRegular) {
  FrameTimingMonitor m;
  for (int i = 0; i < 100; ++i) m.Add(i, i / 25.0);
  const FrameTimingReport r = m.Report();
  EXPECT_EQ(r.intervals, 99);
  EXPECT_NEAR(r.base_interval_s, 0.04, 1e-6);
  EXPECT_FALSE(r.irregular_timing());
  EXPECT_EQ(r.Message(), "");
}

TEST(FrameTiming, MillisecondRoundingAt60HzIsRegular) {
  // Matroska stores ms: 60 Hz frames lie at 16 or 17 ms steps.
  FrameTimingMonitor m;
  for (int i = 0; i < 120; ++i) m.Add(i, std::round(i * 1000.0 / 60.0) / 1000.0);
  EXPECT_FALSE(m.Report().irregular_timing());
}

TEST(FrameTiming, SkippedFramesAreNoGapsInTime) {
  // Frames 10 and 20-22 did not decode: the index gap explains the time gap.
  FrameTimingMonitor m;
  for (int i = 0; i < 50; ++i)
    if (i != 10 && (i < 20 || i > 22)) m.Add(i, i * 0.04);
  const FrameTimingReport r = m.Report();
  EXPECT_FALSE(r.irregular_timing());
  EXPECT_EQ(r.gaps, 0);
}

TEST(FrameTiming, EveryThirdFrameDroppedGivesGapsAfterTheOddFrames) {
  // 25 Hz recording, frames 2, 5, 8, ... never written: consecutive indices,
  // intervals 40, 80, 40, 80, ... ms.
  FrameTimingMonitor m;
  for (int k = 0; k < 30; ++k) m.Add(k, (3 * k / 2) / 25.0);
  const FrameTimingReport r = m.Report();
  EXPECT_EQ(r.intervals, 29);
  EXPECT_NEAR(r.base_interval_s, 0.04, 1e-6);
  EXPECT_EQ(r.gaps, 14);  // after k = 1, 3, ..., 27
  EXPECT_EQ(r.irregular, 14);
  ASSERT_EQ(r.gap_after.size(), 14u);
  EXPECT_EQ(r.gap_after.front(), (FrameRange{1, 1}));
  EXPECT_EQ(r.gap_after.back(), (FrameRange{27, 27}));
  EXPECT_NEAR(r.longest_interval_s, 0.08, 1e-6);
  EXPECT_EQ(r.longest_after_frame, 1);
  EXPECT_NEAR(r.mean_interval_s, (15 * 0.04 + 14 * 0.08) / 29, 1e-6);
  EXPECT_THAT(r.Message(), HasSubstr("14 gaps (longest 80.0 ms after frame 1), after frames 1, 3"));
}

TEST(FrameTiming, OneLongPauseIsOneGap) {
  FrameTimingMonitor m;
  for (int i = 0; i < 20; ++i) m.Add(i, i * 0.04 + (i >= 12 ? 2.0 : 0.0));
  const FrameTimingReport r = m.Report();
  EXPECT_EQ(r.gaps, 1);
  EXPECT_EQ(r.gap_after, (std::vector<FrameRange>{{11, 11}}));
  EXPECT_NEAR(r.longest_interval_s, 2.04, 1e-6);
}

}  // namespace
}  // namespace aerostack
