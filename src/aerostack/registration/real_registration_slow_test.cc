// Registration of all 1820 consecutive pairs of EgTest01 (issue 4
// acceptance; slow): every pair registers with a median inlier residual
// below 0.5 px. Skips when the video is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "aerostack/io/frame_source.h"
#include "aerostack/registration/track_manager.h"
#include "aerostack/util/test_support.h"
#include "aerostack/util/timer.h"

namespace aerostack {
namespace {

TEST(RealRegistrationSlowTest, EgTest01AllPairs) {
  const auto video = aerostack::testing::SharedDataPath("data/egtest01/egTest01.mp4");
  if (!video) GTEST_SKIP() << "../shared/data/egtest01/egTest01.mp4 not found";
  auto source = FrameSource::Open(*video);
  TrackManager tracks(RegistrationOptions{});
  cv::Mat gray;
  std::vector<double> residuals;
  int pairs = 0, unregistered = 0;
  double ms = 0;
  while (source->Read(&gray)) {
    Stopwatch watch;
    const RegistrationResult r = tracks.Process(gray);
    ms += watch.ElapsedMs();
    if (r.frame_index == 0) continue;
    ++pairs;
    if (!r.registered) {
      ++unregistered;
      ADD_FAILURE() << "frame " << r.frame_index << " unregistered: " << r.failure;
      continue;
    }
    residuals.push_back(r.median_residual_px);
    EXPECT_LT(r.median_residual_px, 0.5) << "frame " << r.frame_index;
  }
  std::sort(residuals.begin(), residuals.end());
  std::printf(
      "EgTest01: %d pairs, %d unregistered; median inlier residual per pair: median %.3f max "
      "%.3f px; %.1f ms/frame\n",
      pairs, unregistered, residuals.empty() ? 0 : residuals[residuals.size() / 2],
      residuals.empty() ? 0 : residuals.back(), ms / (pairs + 1));
  EXPECT_EQ(pairs, 1820);
  EXPECT_EQ(unregistered, 0);
}

}  // namespace
}  // namespace aerostack
