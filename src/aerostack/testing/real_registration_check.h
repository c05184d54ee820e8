// Shared check of the real-imagery registration tests (acceptance):
// every consecutive pair registers with a median inlier residual below
// 0.5 px; the figures are printed.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "aerostack/io/frame_source.h"
#include "aerostack/registration/track_manager.h"
#include "aerostack/util/timer.h"

namespace aerostack::testing {

constexpr double kMaxMedianResidualPx = 0.5;

// Registers every consecutive pair of `input`, checks each and prints the
// figures; returns the number of pairs.
inline int RegisterAll(const std::string& input, const std::string& name) {
  auto source = FrameSource::Open(input);
  TrackManager tracks(RegistrationOptions{});
  cv::Mat gray;
  std::vector<double> residuals;
  std::vector<int> inliers;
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
      ADD_FAILURE() << name << " frame " << r.frame_index << " unregistered: " << r.failure;
      continue;
    }
    residuals.push_back(r.median_residual_px);
    inliers.push_back(r.inliers);
    EXPECT_LT(r.median_residual_px, kMaxMedianResidualPx) << name << " frame " << r.frame_index;
  }
  EXPECT_GT(pairs, 0);
  std::sort(residuals.begin(), residuals.end());
  std::sort(inliers.begin(), inliers.end());
  std::printf(
      "%s: %d pairs, %d unregistered; median inlier residual per pair: median %.3f max %.3f px; "
      "inliers per pair: min %d median %d; %.1f ms/frame\n",
      name.c_str(), pairs, unregistered, residuals.empty() ? 0 : residuals[residuals.size() / 2],
      residuals.empty() ? 0 : residuals.back(), inliers.empty() ? 0 : inliers.front(),
      inliers.empty() ? 0 : inliers[inliers.size() / 2], ms / (pairs + 1));
  EXPECT_EQ(unregistered, 0);
  return pairs;
}

}  // namespace aerostack::testing
