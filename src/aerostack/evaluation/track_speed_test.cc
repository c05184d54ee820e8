#include "aerostack/evaluation/track_speed.h"

#include <gtest/gtest.h>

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
  const TrackSpeedResult r = CompareTrackSpeeds(
      EvaluationOptions{}, c.gt, c.det, {{9, 0, 79, 80, 79 / kFps, 27.0, 27.0, 0}}, c.H, s);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_NEAR(r.rows[0].gt_speed_kmh, 27.0, 1e-9);
  c.H[40] = Homography(1, 0, -2, 0, 1, 0, 0, 0, 1);  // the jump now counts
  const TrackSpeedResult jump = CompareTrackSpeeds(
      EvaluationOptions{}, c.gt, c.det, {{9, 0, 79, 80, 79 / kFps, 27.0, 27.0, 0}}, c.H, s);
  EXPECT_GT(jump.rows[0].gt_speed_kmh, 30.0);
}

}  // namespace
}  // namespace aerostack
