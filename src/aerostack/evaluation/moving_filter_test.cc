#include "aerostack/evaluation/moving_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

// Camera zooming in by 1 % and panning by (3, -1) px per frame.
Homography CameraStep() { return {1.01, 0, 3, 0, 1.01, -1, 0, 0, 1}; }

// Image position at frame t of a ground point that sat at p0 in frame 0 and
// has moved `ground_px(t)` (frame-0 pixels) along x since.
template <typename GroundOffset>
cv::Point2d ImagePosition(cv::Point2d p0, int t, GroundOffset ground_px) {
  cv::Point2d p{p0.x + ground_px(t), p0.y};
  for (int f = 1; f <= t; ++f) p = Apply(CameraStep(), p);
  return p;
}

GtObject BoxAt(int frame, int id, cv::Point2d centre) {
  return {.frame = frame, .id = id, .box = {centre.x - 5, centre.y - 10, 10, 20}};
}

std::map<int, Homography> Camera(int frames) {
  std::map<int, Homography> H;
  H[0] = Homography::eye();
  for (int f = 1; f < frames; ++f) H[f] = CameraStep();
  return H;
}

bool Considered(const GroundTruth& gt, int frame, int id) {
  for (const GtObject& o : gt.objects) {
    if (o.frame == frame && o.id == id) return o.consider;
  }
  ADD_FAILURE() << "no box of id " << id << " at frame " << frame;
  return false;
}

TEST(MovingFilterTest, MarksParkedAndStoppedVehiclesThroughTheCameraMotion) {
  // 0.3 m/px and 25 Hz: 1 px/frame (in frame-0 pixels, before the zoom) is
  // 27 km/h in frame 0. Id 1 is parked; id 2 drives at 0.5 px/frame until
  // frame 50 and then stands still. The 1 % zoom per frame makes frame-t
  // pixels 1.01^t times smaller, so speeds are checked in frame-t pixels.
  const int frames = 100;
  auto drive = [](int t) { return 0.5 * std::min(t, 50); };
  GroundTruth gt;
  for (int t = 0; t < frames; ++t) {
    gt.objects.push_back(BoxAt(t, 1, ImagePosition({40, 50}, t, [](int) { return 0.0; })));
    gt.objects.push_back(BoxAt(t, 2, ImagePosition({60, 30}, t, drive)));
  }
  MovingFilterOptions options;
  options.gsd_m_per_px = 0.3;
  options.fps = 25;
  options.window_frames = 25;
  const MovingFilterResult result = MarkStationaryDoNotCare(Camera(frames), options, &gt);
  EXPECT_EQ(result.unknown, 0);

  int marked = 0;
  for (int t = 0; t < frames; ++t) {
    EXPECT_FALSE(Considered(gt, t, 1)) << "parked car at frame " << t;
    // Window [a, b] clamped to the track; the ground distance over it, in
    // frame-b pixels, divided by its length.
    const int a = std::max(0, t - 12), b = std::min(frames - 1, t + 12);
    const double speed_kmh = (drive(b) - drive(a)) * std::pow(1.01, b) / (b - a) * 27.0;
    const bool moving = speed_kmh >= 5.0;
    EXPECT_EQ(Considered(gt, t, 2), moving) << "frame " << t << ", " << speed_kmh << " km/h";
    if (!moving) ++marked;
  }
  EXPECT_EQ(result.marked, frames + marked);
  // Driving frames away from the stop are kept; standing ones are marked.
  EXPECT_TRUE(Considered(gt, 30, 2));
  EXPECT_FALSE(Considered(gt, 70, 2));
}

TEST(MovingFilterTest, UnknownSpeedKeepsTheBox) {
  GroundTruth gt;
  // Id 1: parked, seen for 40 frames; frame 30 is unregistered. Id 2: seen
  // for 5 frames only, too short for a 25-frame window. Id 3: already DNC.
  for (int t = 0; t < 40; ++t) {
    gt.objects.push_back(BoxAt(t, 1, ImagePosition({40, 50}, t, [](int) { return 0.0; })));
  }
  for (int t = 10; t < 15; ++t) gt.objects.push_back(BoxAt(t, 2, {100, 100}));
  gt.objects.push_back(BoxAt(20, 3, {10, 10}));
  gt.objects.back().consider = false;
  std::map<int, Homography> H = Camera(40);
  H[30] = Homography::zeros();

  const MovingFilterResult result = MarkStationaryDoNotCare(H, {}, &gt);
  for (int t = 0; t < 40; ++t) {
    // The window of t reaches frame 30's homography when a < 30 <= b.
    const int a = std::max(0, t - 12), b = std::min(39, t + 12);
    const bool unknown = a < 30 && 30 <= b;
    EXPECT_EQ(Considered(gt, t, 1), unknown) << "frame " << t;
  }
  for (int t = 10; t < 15; ++t) EXPECT_TRUE(Considered(gt, t, 2));
  EXPECT_FALSE(Considered(gt, 20, 3));
  const long long unknown_1 = 22;  // frames 18..39
  EXPECT_EQ(result.unknown, 5 + unknown_1);
  EXPECT_EQ(result.marked, 40 - unknown_1);
}

TEST(MovingFilterTest, RejectsAbsurdOptions) {
  GroundTruth gt;
  for (auto bad :
       {MovingFilterOptions{.min_speed_kmh = -1}, MovingFilterOptions{.window_frames = 1},
        MovingFilterOptions{.gsd_m_per_px = 0}, MovingFilterOptions{.fps = std::nan("")}}) {
    EXPECT_THROW(MarkStationaryDoNotCare({}, bad, &gt), Error);
  }
}

}  // namespace
}  // namespace aerostack
