#include "aerostack/evaluation/track_speed.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aerostack {
namespace {

constexpr double kGsd = 0.3, kFps = 25.0;

// A vehicle at 1 px/frame over the ground (27 km/h at 0.3 m/px, 25 Hz) seen
// by a camera moving 2 px/frame the same way: in the image it drifts back
// by 1 px/frame, the homographies restore its ground speed.
struct Case {
  GroundTruth gt;
  std::vector<FrameDetections> det;
  std::map<int, Homography> H;
  Case(int frames) {
    for (int f = 0; f < frames; ++f) {
      GtObject o;
      o.frame = f;
      o.id = 4;
      o.box = {200.0 - f, 100, 12, 6};
      gt.objects.push_back(o);
      Detection d;
      d.box = o.box;
      d.id = 9;
      det.push_back({f, {d}});
      if (f > 0) H[f] = Homography(1, 0, -2, 0, 1, 0, 0, 0, 1);
    }
  }
};

TEST(TrackSpeed, HandComputedThroughCameraMotion) {
  Case c(80);
  TrackSpeedOptions s{kGsd, kFps, 2.0};
  const std::vector<TrackSummary> tracks = {{9, 0, 79, 80, 79 / kFps, 28.0, 30.0, 0},
                                            {9, 0, 20, 21, 20 / kFps, 99.0, 99.0, 0},
                                            {5, 0, 79, 80, 79 / kFps, 10.0, 10.0, 0}};
  const TrackSpeedResult r = CompareTrackSpeeds(EvaluationOptions{}, c.gt, c.det, tracks, c.H, s);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_EQ(r.rows[0].gt_id, 4);
  EXPECT_NEAR(r.rows[0].gt_speed_kmh, 27.0, 1e-9);
  EXPECT_NEAR(r.mae_kmh, 1.0, 1e-9);
  EXPECT_NEAR(r.mean_relative, 1.0 / 27.0, 1e-9);
  EXPECT_NEAR(r.max_abs_relative, 1.0 / 27.0, 1e-9);
  EXPECT_EQ(r.shorter, 1);
  EXPECT_EQ(r.unmatched, 1);  // track 5 has no detection on the gt object
}

// A cut at frame 40 (zero homography) moves the image by 50 px: the step
// across it is left out, the others give the true speed.
TEST(TrackSpeed, SkipsUnregisteredSteps) {
  Case c(80);
  c.H[40] = Homography::zeros();
  for (GtObject& o : c.gt.objects)
    if (o.frame >= 40) o.box.x += 50;
  for (FrameDetections& fd : c.det)
    if (fd.frame >= 40) fd.detections[0].box.x += 50;
  TrackSpeedOptions s{kGsd, kFps, 2.0};
  const TrackSpeedResult r = CompareTrackSpeeds(EvaluationOptions{}, c.gt, c.det,
                                                {{9, 0, 79, 80, 79 / kFps, 27.0, 27.0, 0}}, c.H, s);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_NEAR(r.rows[0].gt_speed_kmh, 27.0, 1e-9);
  c.H[40] = Homography(1, 0, -2, 0, 1, 0, 0, 0, 1);  // the jump now counts
  const TrackSpeedResult jump = CompareTrackSpeeds(
      EvaluationOptions{}, c.gt, c.det, {{9, 0, 79, 80, 79 / kFps, 27.0, 27.0, 0}}, c.H, s);
  EXPECT_GT(jump.rows[0].gt_speed_kmh, 30.0);
}

// A vehicle driving diagonally at (0.5, 0.5) px/frame, its box on the pixel
// grid: the centre steps (1, 0), (0, 1), (1, 0), ... Single-frame steps sum
// 1 px/frame (27 km/h at 0.3 m/px, 25 Hz), two-frame steps the driven
// sqrt(2) / 2 px/frame (19.09 km/h).
TEST(TrackSpeed, LongerGroundTruthStepsRemoveThePixelGrid) {
  GroundTruth gt;
  std::vector<FrameDetections> det;
  std::map<int, Homography> H;
  for (int f = 0; f <= 80; ++f) {
    GtObject o;
    o.frame = f;
    o.id = 4;
    o.box = {100.0 + (f + 1) / 2, 100.0 + f / 2, 12, 6};
    gt.objects.push_back(o);
    Detection d;
    d.box = o.box;
    d.id = 9;
    det.push_back({f, {d}});
    if (f > 0) H[f] = Homography::eye();
  }
  const std::vector<TrackSummary> tracks = {{9, 0, 80, 81, 80 / kFps, 20.0, 30.0, 0}};
  const TrackSpeedResult single =
      CompareTrackSpeeds(EvaluationOptions{}, gt, det, tracks, H, {kGsd, kFps, 2.0, 0.0});
  ASSERT_EQ(single.rows.size(), 1u);
  EXPECT_NEAR(single.rows[0].gt_speed_kmh, 27.0, 1e-9);
  const TrackSpeedResult two =
      CompareTrackSpeeds(EvaluationOptions{}, gt, det, tracks, H, {kGsd, kFps, 2.0, 2 / kFps});
  ASSERT_EQ(two.rows.size(), 1u);
  const double driven_kmh = std::sqrt(0.5) * kGsd * kFps * 3.6;
  EXPECT_NEAR(two.rows[0].gt_speed_kmh, driven_kmh, 1e-9);
  EXPECT_NEAR(two.mean_relative, (20.0 - driven_kmh) / driven_kmh, 1e-9);
  // A step longer than the track: one step from its first to its last frame.
  const TrackSpeedResult whole =
      CompareTrackSpeeds(EvaluationOptions{}, gt, det, tracks, H, {kGsd, kFps, 2.0, 10.0});
  ASSERT_EQ(whole.rows.size(), 1u);
  EXPECT_NEAR(whole.rows[0].gt_speed_kmh, driven_kmh, 1e-9);
  // The last 20 boxes cut by the border, their centres 10 px off: left out
  // at visibility >= 1, the path ends at frame 60.
  for (GtObject& o : gt.objects) {
    if (o.frame > 60) {
      o.box.x += 10;
      o.visibility = 0.5;
    }
  }
  EXPECT_GT(CompareTrackSpeeds(EvaluationOptions{}, gt, det, tracks, H,
                               {kGsd, kFps, 2.0, 2 / kFps, 0.0})
                .rows[0]
                .gt_speed_kmh,
            1.1 * driven_kmh);
  const TrackSpeedResult visible =
      CompareTrackSpeeds(EvaluationOptions{}, gt, det, tracks, H, {kGsd, kFps, 2.0, 2 / kFps, 1.0});
  ASSERT_EQ(visible.rows.size(), 1u);
  EXPECT_NEAR(visible.rows[0].gt_speed_kmh, driven_kmh, 1e-9);
}

}  // namespace
}  // namespace aerostack
