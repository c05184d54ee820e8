#include "aerostack/evaluation/frame_times.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "aerostack/evaluation/track_speed.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

constexpr double kFps = 25.0, kGsd = 0.3;

// Frames 0..89 of a 25 Hz clip with every third one (2, 5, 8, ...) dropped:
// the copy's frame k is the original frame floor(3k / 2) at that frame's time.
std::vector<FrameDetections> DroppedCopy(int original_frames) {
  std::vector<FrameDetections> out;
  int k = 0;
  for (int f = 0; f < original_frames; ++f) {
    if (f % 3 == 2) continue;
    out.push_back({k++, {}, f / kFps});
  }
  return out;
}

TEST(FrameTimes, RenumbersToTheOriginalFrames) {
  std::vector<FrameDetections> det = DroppedCopy(90);
  ASSERT_EQ(det.size(), 60u);
  std::vector<TrackSummary> tracks = {{7, 2, 59, 58, 0, 0, 0, 0}};
  RenumberFramesByTime(kFps, "run.jsonl", &det, &tracks);
  for (size_t k = 0; k < det.size(); ++k) EXPECT_EQ(det[k].frame, static_cast<int>(3 * k / 2));
  EXPECT_EQ(tracks[0].first_frame, 3);
  EXPECT_EQ(tracks[0].last_frame, 88);
}

TEST(FrameTimes, RejectsMissingTimesCollisionsAndUnknownTrackFrames) {
  std::vector<FrameDetections> det = DroppedCopy(9);
  det[3].time_s = -1;  // a CSV has no times
  EXPECT_THROW(RenumberFramesByTime(kFps, "run.csv", &det, nullptr), Error);
  det = DroppedCopy(9);
  det[2].time_s = det[1].time_s + 0.01;  // rounds onto frame 1 as well
  EXPECT_THROW(RenumberFramesByTime(kFps, "run.jsonl", &det, nullptr), Error);
  det = DroppedCopy(9);
  std::vector<TrackSummary> tracks = {{1, 0, 6, 6, 0, 0, 0, 0}};  // the copy has frames 0..5
  EXPECT_THROW(RenumberFramesByTime(kFps, "run.jsonl", &det, &tracks), Error);
}

// A vehicle at 1 px/frame (27 km/h at 0.3 m/px, 25 Hz) up to frame 60 and
// 2 px/frame after it, on a still camera, seen by a run on the copy with
// every third frame dropped. The track of the copy's frames 0..59 is the
// original's 0..88 (3.52 s): (60 + 2 * 28) px / 88 frames = 116 / 88 * 27
// km/h. Taken as original frames 0..59 it would span only the slow part.
double X(double frame) { return frame <= 60 ? 100 + frame : 160 + 2 * (frame - 60); }

TEST(FrameTimes, TrackSpeedOfADroppedCopyAgainstTheOriginalGroundTruth) {
  GroundTruth gt;
  std::map<int, Homography> H;
  for (int f = 0; f < 90; ++f) {
    GtObject o;
    o.frame = f;
    o.id = 4;
    o.box = {X(f), 100, 12, 6};
    gt.objects.push_back(o);
    if (f > 0) H[f] = Homography::eye();
  }
  std::vector<FrameDetections> det = DroppedCopy(90);
  for (FrameDetections& fd : det) {
    Detection d;
    d.box = {X(std::round(fd.time_s * kFps)), 100, 12, 6};
    d.id = 9;
    fd.detections = {d};
  }
  const double gt_kmh = 116.0 / 88.0 * 27.0;
  std::vector<TrackSummary> tracks = {{9, 0, 59, 60, 88 / kFps, gt_kmh * 1.02, 50.0, 0}};
  const TrackSpeedOptions speed{kGsd, kFps, 2.0, 0.0};

  const TrackSpeedResult as_is = CompareTrackSpeeds(EvaluationOptions{}, gt, det, tracks, H, speed);
  ASSERT_EQ(as_is.rows.size(), 1u);
  EXPECT_NEAR(as_is.rows[0].gt_speed_kmh, 27.0, 1e-9);  // the slow part only

  RenumberFramesByTime(kFps, "run.jsonl", &det, &tracks);
  const TrackSpeedResult r = CompareTrackSpeeds(EvaluationOptions{}, gt, det, tracks, H, speed);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_EQ(r.rows[0].gt_id, 4);
  EXPECT_NEAR(r.rows[0].gt_speed_kmh, gt_kmh, 1e-9);
  EXPECT_NEAR(r.mean_relative, 0.02, 1e-9);
  EXPECT_NEAR(r.mean_abs_relative, 0.02, 1e-9);
}

}  // namespace
}  // namespace aerostack
