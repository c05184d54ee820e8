#include "aerostack/tracking/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <random>
#include <set>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

constexpr double kGsd = 0.3;  // m/px
constexpr double kFps = 25.0;
constexpr double kSpeedTolKmh = 1.5;
constexpr double kPi = 3.14159265358979323846;

// A synthetic flight: vehicles at constant ground velocity (world px/s), a
// camera that translates, wobbles and yaws; image = R(yaw) (world - c(t)).
// Detections are the vehicles' 12 x 6 px boxes with centre noise.
struct Vehicle {
  cv::Point2d start;     // world px at t = 0
  cv::Point2d velocity;  // world px/s
  double speed_kmh() const { return std::hypot(velocity.x, velocity.y) * kGsd * 3.6; }
};

struct Scene {
  std::vector<Vehicle> vehicles;
  double camera_speed_px_s = 60;  // along +x
  double wobble_px = 0;           // sinusoidal camera jitter amplitude
  double yaw_rate_rad_s = 0;
  double noise_px = 0.3;

  cv::Matx33d ImageFromWorld(double t) const {
    const double yaw = yaw_rate_rad_s * t;
    const cv::Point2d c(camera_speed_px_s * t + wobble_px * std::sin(2 * kPi * 1.5 * t),
                        wobble_px * std::cos(2 * kPi * 1.1 * t));
    const double co = std::cos(yaw), si = std::sin(yaw);
    const cv::Matx33d R(co, -si, 0, si, co, 0, 0, 0, 1);
    const cv::Matx33d T(1, 0, -c.x, 0, 1, -c.y, 0, 0, 1);
    return R * T;
  }
  cv::Point2d ImagePosition(int k, double t) const {
    const cv::Point2d w = vehicles[k].start + vehicles[k].velocity * t;
    return Apply(ImageFromWorld(t), w);
  }
};

struct Observed {
  int vehicle = -1;
  Detection detection;
  double time_s = 0;
};

// Runs the tracker over `frames` (frame numbers; gaps are dropped frames),
// skipping vehicle k on the frames in hidden[k]. Returns every output
// detection with the vehicle it came from.
std::vector<Observed> RunTracker(const Scene& scene, const std::vector<int>& frames,
                                 const TrackingOptions& options,
                                 const std::map<int, std::set<int>>& hidden,
                                 std::vector<TrackSummary>* finished,
                                 std::set<int> unregistered = {}) {
  Tracker tracker(options, kGsd, kFps);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, scene.noise_px);
  std::vector<Observed> out;
  double prev_t = -1;
  for (int f : frames) {
    const double t = f / kFps;
    TrackerFrame tf;
    tf.frame = f;
    tf.time_s = t;
    tf.registered = prev_t >= 0 && unregistered.count(f) == 0;
    if (prev_t >= 0) {
      tf.H_curr_from_prev = scene.ImageFromWorld(t) * scene.ImageFromWorld(prev_t).inv();
    }
    std::vector<Detection> dets;
    std::vector<int> who;
    for (int k = 0; k < static_cast<int>(scene.vehicles.size()); ++k) {
      if (auto it = hidden.find(k); it != hidden.end() && it->second.count(f)) continue;
      const cv::Point2d c = scene.ImagePosition(k, t) + cv::Point2d(noise(rng), noise(rng));
      Detection d;
      d.box = {c.x - 6, c.y - 3, 12, 6};
      dets.push_back(d);
      who.push_back(k);
    }
    tracker.Update(tf, &dets, finished);
    for (size_t i = 0; i < dets.size(); ++i) out.push_back({who[i], dets[i], t});
    prev_t = t;
  }
  tracker.Finish(finished);
  return out;
}

Scene TwoLanes(int per_lane) {
  Scene s;
  for (int i = 0; i < per_lane; ++i) {
    s.vehicles.push_back({{100.0 + 60 * i, 200}, {46.3, 0}});   // 50 km/h east
    s.vehicles.push_back({{700.0 - 60 * i, 222}, {-37.0, 0}});  // 40 km/h west
  }
  return s;
}

std::vector<int> Frames(int n) {
  std::vector<int> f;
  for (int i = 0; i < n; ++i) f.push_back(i);
  return f;
}

// Every vehicle keeps one id; ids differ between vehicles.
void ExpectOneIdPerVehicle(const std::vector<Observed>& obs, size_t vehicles) {
  std::map<int, std::set<int>> ids;
  std::map<int, int> owner;
  for (const Observed& o : obs) {
    if (o.detection.id < 0) continue;
    ids[o.vehicle].insert(o.detection.id);
    auto [it, inserted] = owner.emplace(o.detection.id, o.vehicle);
    EXPECT_EQ(it->second, o.vehicle) << "id " << o.detection.id << " on two vehicles";
  }
  EXPECT_EQ(ids.size(), vehicles);
  for (const auto& [v, s] : ids) EXPECT_EQ(s.size(), 1u) << "vehicle " << v;
}

TEST(Tracker, KeepsIdsAndSpeedsUnderCameraWobbleYawOcclusionAndDroppedFrames) {
  Scene scene = TwoLanes(3);
  scene.wobble_px = 6;
  scene.yaw_rate_rad_s = 0.05;
  std::vector<int> frames;
  for (int f = 0; f < 150; ++f) {
    if (f >= 60 && f <= 62) continue;  // three dropped frames
    frames.push_back(f);
  }
  std::map<int, std::set<int>> hidden;
  for (int f = 80; f < 88; ++f) hidden[2].insert(f);  // 0.32 s under a tree
  std::vector<TrackSummary> finished;
  const std::vector<Observed> obs = RunTracker(scene, frames, TrackingOptions{}, hidden, &finished);
  ExpectOneIdPerVehicle(obs, scene.vehicles.size());
  std::map<int, int> hits;
  for (const Observed& o : obs) {
    if (o.detection.id < 0) continue;
    if (++hits[o.detection.id] < 15) continue;
    ASSERT_TRUE(o.detection.has_motion);
    const Vehicle& v = scene.vehicles[o.vehicle];
    EXPECT_NEAR(o.detection.speed_kmh, v.speed_kmh(), kSpeedTolKmh) << "frame " << o.time_s * kFps;
  }
  ASSERT_EQ(finished.size(), scene.vehicles.size());
  for (const TrackSummary& t : finished) {
    EXPECT_EQ(t.last_frame, 149);
    const int vehicle = [&] {
      for (const Observed& o : obs)
        if (o.detection.id == t.id) return o.vehicle;
      return -1;
    }();
    ASSERT_GE(vehicle, 0);
    const double truth = scene.vehicles[vehicle].speed_kmh();
    EXPECT_NEAR(t.mean_speed_kmh, truth, kSpeedTolKmh) << "track " << t.id;
    EXPECT_NEAR(t.path_length_m, truth / 3.6 * t.duration_s, 1.0);
    EXPECT_NEAR(t.duration_s, (t.last_frame - t.first_frame) / kFps, 1e-9);
  }
}

// Heading: clockwise from image up; with no yaw, east is 90 and west 270.
TEST(Tracker, HeadingAndImageVelocity) {
  Scene scene = TwoLanes(1);
  std::vector<TrackSummary> finished;
  const std::vector<Observed> obs = RunTracker(scene, Frames(60), TrackingOptions{}, {}, &finished);
  const Observed& last_east = [&]() -> const Observed& {
    for (size_t i = obs.size(); i-- > 0;)
      if (obs[i].vehicle == 0) return obs[i];
    return obs.front();
  }();
  ASSERT_TRUE(last_east.detection.has_motion);
  EXPECT_NEAR(last_east.detection.heading_deg, 90.0, 2.0);
  EXPECT_NEAR(last_east.detection.vx_px, 46.3 / kFps, 0.05);  // camera motion removed
  EXPECT_NEAR(last_east.detection.vy_px, 0.0, 0.05);
  const Observed& last_west = obs.back().vehicle == 1 ? obs.back() : obs[obs.size() - 2];
  EXPECT_NEAR(last_west.detection.heading_deg, 270.0, 2.0);
}

// Births wait for confirm_hits; a detection from a stack confirms at once.
TEST(Tracker, ConfirmationAndStackSeed) {
  TrackingOptions options;
  options.stack_confirms = true;
  Tracker tracker(options, kGsd, kFps);
  std::vector<TrackSummary> finished;
  for (int f = 0; f < 3; ++f) {
    std::vector<Detection> dets(2);
    dets[0].box = {100.0 + 2 * f, 100, 12, 6};
    dets[1].box = {300.0 + 2 * f, 100, 12, 6};
    dets[1].stack_id = 7;
    dets[1].source = "stack";
    tracker.Update({f, f / kFps, f > 0, Homography::eye()}, &dets, &finished);
    EXPECT_EQ(dets[0].id >= 0, f + 1 >= options.confirm_hits) << "frame " << f;
    EXPECT_GE(dets[1].id, 0) << "frame " << f;
  }
  options.stack_confirms = false;
  Tracker plain(options, kGsd, kFps);
  std::vector<Detection> dets(1);
  dets[0].box = {300, 100, 12, 6};
  dets[0].stack_id = 7;
  plain.Update({0, 0, false, Homography::eye()}, &dets, &finished);
  EXPECT_EQ(dets[0].id, -1);
}

// An unregistered frame (a cut) ends every track: new ids afterwards.
TEST(Tracker, UnregisteredFrameEndsEveryTrack) {
  Scene scene = TwoLanes(2);
  std::vector<TrackSummary> finished;
  const std::vector<Observed> obs =
      RunTracker(scene, Frames(80), TrackingOptions{}, {}, &finished, {40});
  int max_before = 0, min_after = 1 << 30;
  for (const Observed& o : obs) {
    if (o.detection.id < 0) continue;
    const int f = static_cast<int>(std::lround(o.time_s * kFps));
    if (f < 40) max_before = std::max(max_before, o.detection.id);
    if (f >= 40) min_after = std::min(min_after, o.detection.id);
  }
  EXPECT_GT(min_after, max_before);
  ASSERT_EQ(finished.size(), 2 * scene.vehicles.size());
  for (size_t i = 0; i < scene.vehicles.size(); ++i) EXPECT_EQ(finished[i].last_frame, 39);
}

// A track ends after max_coast_s without detection, not before.
TEST(Tracker, CoastsForMaxCoastSeconds) {
  Scene scene = TwoLanes(1);
  std::map<int, std::set<int>> hidden;
  for (int f = 20; f < 60; ++f) hidden[0].insert(f);
  std::vector<TrackSummary> finished;
  TrackingOptions options;
  options.max_coast_s = 0.5;  // 12.5 frames
  const std::vector<Observed> obs = RunTracker(scene, Frames(40), options, hidden, &finished);
  ASSERT_EQ(finished.size(), 2u);
  EXPECT_EQ(finished[0].last_frame, 19);  // ended while the other still runs
  EXPECT_EQ(finished[1].last_frame, 39);
}

// SORT works in image coordinates: fine with a steady camera, but a
// wobbling camera breaks its tracks where the camera-compensated tracker
// keeps them.
TEST(Tracker, SortBaselineNeedsASteadyCamera) {
  TrackingOptions sort;
  sort.tracker = TrackerKind::kSort;
  std::vector<TrackSummary> finished;
  Scene steady = TwoLanes(2);
  steady.camera_speed_px_s = 0;
  ExpectOneIdPerVehicle(RunTracker(steady, Frames(100), sort, {}, &finished),
                        steady.vehicles.size());

  Scene wobbly = TwoLanes(2);
  wobbly.wobble_px = 10;
  const auto count_ids = [](const std::vector<Observed>& obs) {
    std::set<int> ids;
    for (const Observed& o : obs)
      if (o.detection.id >= 0) ids.insert(o.detection.id);
    return ids.size();
  };
  const size_t sort_ids = count_ids(RunTracker(wobbly, Frames(100), sort, {}, &finished));
  const std::vector<Observed> ours =
      RunTracker(wobbly, Frames(100), TrackingOptions{}, {}, &finished);
  ExpectOneIdPerVehicle(ours, wobbly.vehicles.size());
  EXPECT_GT(sort_ids, wobbly.vehicles.size());
}

// Ids carried per frame by two boxes that move together east at 15 m/s
// (static camera): the first box at y 100, the second offset by `offset`.
std::vector<std::pair<int, int>> PairIds(const TrackingOptions& options, cv::Point2d offset,
                                         int frames) {
  Tracker tracker(options, kGsd, kFps);
  std::vector<TrackSummary> finished;
  std::vector<std::pair<int, int>> ids;
  for (int f = 0; f < frames; ++f) {
    std::vector<Detection> dets(2);
    dets[0].box = {100.0 + 2 * f, 100, 12, 6};
    dets[1].box = {100.0 + 2 * f + offset.x, 100 + offset.y, 12, 6};
    tracker.Update({f, f / kFps, f > 0, Homography::eye()}, &dets, &finished);
    ids.emplace_back(dets[0].id, dets[1].id);
  }
  return ids;
}

// A second box on one vehicle's front (half a box ahead along the motion,
// born with the first, so birth_overlap cannot stop it) ends as a duplicate
// after duplicate_s and starts no new track; without the rule both keep
// their ids. Two vehicles side by side whose boxes overlap as much keep
// theirs.
TEST(Tracker, EndsASecondTrackOnOneVehicleButNotOnItsNeighbour) {
  TrackingOptions options;
  const int frames = 40;
  const int settled =
      options.confirm_hits + static_cast<int>(std::ceil(options.duplicate_s * kFps)) + 1;
  const auto front = PairIds(options, {6, 0}, frames);
  for (int f = settled; f < frames; ++f) {
    EXPECT_GE(front[f].first, 0) << "frame " << f;
    EXPECT_EQ(front[f].second, -1) << "frame " << f;
  }
  EXPECT_EQ(front[settled].first, front[frames - 1].first);
  TrackingOptions off = options;
  off.duplicate_overlap = 1;
  const auto kept = PairIds(off, {6, 0}, frames);
  EXPECT_GE(kept[frames - 1].first, 0);
  EXPECT_GE(kept[frames - 1].second, 0);
  EXPECT_NE(kept[frames - 1].first, kept[frames - 1].second);
  // Side by side: 4 px apart across the motion, the boxes' overlap covers
  // 2/6 of each (above duplicate_overlap), but 4 px > 0.5 x 6 px.
  const auto beside = PairIds(options, {0, 4}, frames);
  EXPECT_EQ(beside[settled], beside[frames - 1]);
  EXPECT_GE(beside[frames - 1].first, 0);
  EXPECT_GE(beside[frames - 1].second, 0);
  EXPECT_NE(beside[frames - 1].first, beside[frames - 1].second);
}

// One car at 40 km/h drives through a 400 x 300 px view, its 20 x 8 px box
// clipped to the image while it enters and leaves (the box's centre then
// moves at half its speed). The finished track's mean speed, from the frames
// of the track's first to last box.
TrackSummary CrossingTrack(cv::Size image_size) {
  const double speed_px_s = 40 / 3.6 / kGsd;
  const double length = 20, width = 8;
  Tracker tracker(TrackingOptions{}, kGsd, kFps);
  std::vector<TrackSummary> finished;
  for (int f = 0;; ++f) {
    const double front = -length + speed_px_s * f / kFps;  // x of the car's front
    const double x0 = std::max(0.0, front - length), x1 = std::min(400.0, front);
    if (x0 >= 400) break;
    std::vector<Detection> dets;
    if (x1 - x0 >= 2) {
      Detection d;
      d.box = {x0, 146, x1 - x0, width};
      dets.push_back(d);
    }
    tracker.Update({f, f / kFps, f > 0, Homography::eye(), image_size}, &dets, &finished);
  }
  tracker.Finish(&finished);
  EXPECT_EQ(finished.size(), 1u);
  return finished.empty() ? TrackSummary{} : finished[0];
}

TEST(Tracker, MeanSpeedLeavesOutTheBoxesCutByTheImageBorder) {
  const TrackSummary known = CrossingTrack({400, 300});
  EXPECT_NEAR(known.mean_speed_kmh, 40.0, 0.4);
  EXPECT_NEAR(known.path_length_m, known.mean_speed_kmh / 3.6 * known.duration_s, 1e-9);
  // Without the image's size every box counts: the entry and exit (20 px of
  // 440 px of the centre's travel at half speed each) pull the mean down.
  const TrackSummary unknown = CrossingTrack({});
  EXPECT_LT(unknown.mean_speed_kmh, 39.0);
  EXPECT_GT(unknown.mean_speed_kmh, 35.0);
}

// With filtered_boxes a confirmed track's detections take the filter's
// centre: under 1.5 px of centre noise, a moving camera and yaw, those
// centres lie closer to the vehicles' true ones than the detector's, and
// the box keeps the detector's size. Off, the detections keep their boxes.
TEST(Tracker, FilteredBoxesLieCloserToTheVehicles) {
  Scene scene = TwoLanes(2);
  scene.wobble_px = 6;
  scene.yaw_rate_rad_s = 0.05;
  scene.noise_px = 1.5;
  auto rms_error = [&](bool filtered, double* mean_w) {
    TrackingOptions options;
    options.filtered_boxes = filtered;
    std::vector<TrackSummary> finished;
    const std::vector<Observed> obs = RunTracker(scene, Frames(100), options, {}, &finished);
    double sum2 = 0, sum_w = 0;
    int n = 0;
    for (const Observed& o : obs) {
      if (o.detection.id < 0) continue;
      const cv::Point2d d = o.detection.box.center() - scene.ImagePosition(o.vehicle, o.time_s);
      sum2 += d.dot(d);
      sum_w += o.detection.box.w;
      ++n;
    }
    EXPECT_GT(n, 300);
    *mean_w = sum_w / std::max(1, n);
    return std::sqrt(sum2 / std::max(1, n));
  };
  double w_raw = 0, w_filtered = 0;
  const double raw = rms_error(false, &w_raw);
  const double filtered = rms_error(true, &w_filtered);
  EXPECT_NEAR(raw, 1.5 * std::sqrt(2.0), 0.3);  // the detector's own noise
  EXPECT_LT(filtered, 0.6 * raw);               // 0.82 against 2.13 px
  EXPECT_DOUBLE_EQ(w_raw, 12.0);
  EXPECT_NEAR(w_filtered, 12.0, 1e-9);
}

// Vehicles pass through the view for a long flight: finished tracks leave
// the tracker, so the live set stays as small as the traffic in view.
TEST(Tracker, MemoryStaysBoundedOnLongFlights) {
  Tracker tracker(TrackingOptions{}, kGsd, kFps);
  std::vector<TrackSummary> finished;
  size_t max_live = 0;
  long long ended = 0;
  for (int f = 0; f < 5000; ++f) {
    std::vector<Detection> dets;
    // A vehicle enters every 10 frames and stays 50 frames: <= 5 in view.
    for (int born = (f / 10) * 10; born > f - 50 && born >= 0; born -= 10) {
      Detection d;
      d.box = {50.0 + 2 * (f - born), 100.0 + (born / 10) % 7 * 30, 12, 6};
      dets.push_back(d);
    }
    finished.clear();
    tracker.Update({f, f / kFps, f > 0, Homography::eye()}, &dets, &finished);
    ended += static_cast<long long>(finished.size());
    max_live = std::max(max_live, tracker.live_tracks());
  }
  // In view, plus those coasting max_coast_s (15 frames) after leaving.
  const size_t coasting = static_cast<size_t>(std::ceil(TrackingOptions{}.max_coast_s * kFps / 10));
  EXPECT_LE(max_live, 5u + coasting);
  EXPECT_GE(ended, 490);
}

TEST(TrackingOptions, CheckNamesTheField) {
  TrackingOptions o;
  o.max_coast_s = -1;
  try {
    o.Check();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tracking.max_coast_s"), std::string::npos) << e.what();
  }
  TrackerKind k;
  EXPECT_TRUE(FromString("sort", &k));
  EXPECT_EQ(k, TrackerKind::kSort);
  EXPECT_EQ(ToString(TrackerKind::kAerostack), "aerostack");
  EXPECT_FALSE(FromString("deepsort", &k));
}

}  // namespace
}  // namespace aerostack
