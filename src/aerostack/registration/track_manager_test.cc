#include "aerostack/registration/track_manager.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <set>

#include "aerostack/testing/synthetic_scene.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

using testing::SyntheticScene;

double CornerError(const Homography& A, const Homography& B, cv::Size size) {
  const auto a = MappedCorners(A, size.width, size.height);
  const auto b = MappedCorners(B, size.width, size.height);
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, cv::norm(a[i] - b[i]));
  return worst;
}

SyntheticScene StaticScene() {
  return SyntheticScene(SyntheticScene::Texture({900, 700}, 3), {480, 360}, {1.3, -0.7}, 0.002,
                        1.001, {});
}

// In a static scene no track is a motion candidate, so with
// fb_check_subsample = k only about every k-th track gets the backward check;
// with k = 1 every forward survivor does, and both register equally well.
TEST(TrackManagerTest, BackwardCheckOnCandidatesAndASubsample) {
  const SyntheticScene scene = StaticScene();
  for (int k : {1, 4}) {
    RegistrationOptions options;
    options.max_features = 1500;
    options.fb_check_subsample = k;
    TrackManager tracks(options);
    for (int t = 0; t < 12; ++t) {
      const auto frame = scene.Render(t);
      const RegistrationResult r = tracks.Process(frame.image);
      if (t == 0) continue;
      ASSERT_TRUE(r.registered) << "k " << k << " frame " << t << ": " << r.failure;
      EXPECT_LT(CornerError(r.H_curr_from_prev, frame.H_curr_from_prev, frame.image.size()), 0.05);
      const int checked = tracks.timings().backward_checked;
      if (k == 1) {
        EXPECT_GE(checked, r.tracked);
      } else {
        EXPECT_GT(checked, r.tracked / 8) << "frame " << t;
        EXPECT_LT(checked, r.tracked / 2) << "frame " << t;
      }
    }
  }
}

// KLT starts from the previous homography's prediction at full resolution
// only; when the camera suddenly moves ~15 px more than predicted (frames
// 6..14 skipped), that fails and the frame is tracked again with all levels.
TEST(TrackManagerTest, UnpredictedJumpIsTrackedAgainWithTheFullPyramid) {
  const SyntheticScene scene = StaticScene();
  RegistrationOptions options;
  options.max_features = 1500;
  ASSERT_EQ(options.lk_levels_predicted, 0);
  TrackManager tracks(options);
  for (int t = 0; t <= 5; ++t) {
    const RegistrationResult r = tracks.Process(scene.Render(t).image);
    if (t > 0) {
      ASSERT_TRUE(r.registered) << "frame " << t;
      EXPECT_EQ(tracks.timings().full_pyramid_retries, 0) << "frame " << t;
    }
  }
  Homography H_15_from_5 = Homography::eye();
  for (int t = 6; t <= 15; ++t) H_15_from_5 = scene.Render(t).H_curr_from_prev * H_15_from_5;
  const auto frame = scene.Render(15);
  const RegistrationResult r = tracks.Process(frame.image);
  ASSERT_TRUE(r.registered) << r.failure;
  EXPECT_EQ(tracks.timings().full_pyramid_retries, 1);
  EXPECT_LT(CornerError(r.H_curr_from_prev, H_15_from_5, frame.image.size()), 0.1);
}

// The camera moves ~1.6 px/frame; skipping frame 6 makes frame 7's motion
// twice the predicted one, a prediction error of ~1.6 px > lk_adapt_error_px
// (1 px), so frame 8 tracks with one level more. Frame 8's motion is again one
// step while its prediction (from frame 7) is two: frame 9 keeps the level.
// Frame 9 is predicted right, so frame 10 is back to full resolution only.
TEST(TrackManagerTest, PyramidDepthFollowsThePredictionError) {
  const SyntheticScene scene = StaticScene();
  RegistrationOptions options;
  options.max_features = 1500;
  ASSERT_EQ(options.lk_levels_predicted, 0);
  ASSERT_EQ(options.lk_adapt_error_px, 1.0);
  TrackManager tracks(options);
  int last = -1;
  for (int t : {0, 1, 2, 3, 4, 5, 7, 8, 9, 10}) {
    const auto frame = scene.Render(t);
    Homography H_expected = Homography::eye();
    for (int u = last + 1; u <= t && last >= 0; ++u) {
      H_expected = scene.Render(u).H_curr_from_prev * H_expected;
    }
    const RegistrationResult r = tracks.Process(frame.image);
    last = t;
    if (t == 0) continue;
    ASSERT_TRUE(r.registered) << "frame " << t << ": " << r.failure;
    EXPECT_LT(CornerError(r.H_curr_from_prev, H_expected, frame.image.size()), 0.1)
        << "frame " << t;
    const int expected_levels = t == 1 ? options.lk_levels : (t == 8 || t == 9) ? 1 : 0;
    if (tracks.timings().full_pyramid_retries == 0) {
      EXPECT_EQ(tracks.timings().lk_levels, expected_levels) << "frame " << t;
    }
  }
}

TEST(TrackManagerTest, RegistersAKnownCameraMotion) {
  const SyntheticScene scene = StaticScene();
  RegistrationOptions options;
  options.max_features = 1500;
  TrackManager tracks(options);
  std::vector<double> errors;
  std::set<int64_t> seen;
  int64_t max_id = -1;
  for (int t = 0; t < 25; ++t) {
    const auto frame = scene.Render(t);
    const RegistrationResult r = tracks.Process(frame.image);
    EXPECT_EQ(r.frame_index, t);
    if (t == 0) {
      EXPECT_FALSE(r.registered);
    } else {
      ASSERT_TRUE(r.registered) << "frame " << t << ": " << r.failure;
      errors.push_back(CornerError(r.H_curr_from_prev, frame.H_curr_from_prev, frame.image.size()));
      EXPECT_GT(r.inliers, 500);
      EXPECT_LT(r.median_residual_px, 0.1);
    }
    // Ids are unique; a track that is not new keeps the id it had.
    std::set<int64_t> now;
    int64_t new_min = std::numeric_limits<int64_t>::max();
    for (int i = 0; i < tracks.size(); ++i) {
      EXPECT_TRUE(now.insert(tracks.id(i)).second);
      if (tracks.length(i) == 0) {
        new_min = std::min(new_min, tracks.id(i));
      } else {
        EXPECT_TRUE(seen.count(tracks.id(i))) << tracks.id(i);
      }
    }
    if (new_min != std::numeric_limits<int64_t>::max()) {
      EXPECT_GT(new_min, max_id);
    }
    for (int64_t id : now) max_id = std::max(max_id, id);
    seen.insert(now.begin(), now.end());
    // Positions along each track follow the true motion.
    if (t >= 3) {
      int checked = 0, bad = 0;
      const Homography H3 = frame.H_frame_from_ground * scene.FrameFromGround(t - 3).inv();
      for (int i = 0; i < tracks.size(); ++i) {
        if (tracks.length(i) < 3) continue;
        ++checked;
        const cv::Point2d predicted = Apply(H3, cv::Point2d(tracks.position(i, 3)));
        if (cv::norm(predicted - cv::Point2d(tracks.position(i))) > 0.2) ++bad;
        EXPECT_LT(cv::norm(tracks.H_curr_from(3) * cv::Vec3d(1, 2, 1) - H3 * cv::Vec3d(1, 2, 1)),
                  1.0);
      }
      EXPECT_GT(checked, 500);
      EXPECT_LT(bad, checked / 50) << "frame " << t;
    }
    EXPECT_LE(tracks.size(), options.max_features);
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.05);
  EXPECT_LT(errors.back(), 0.2);
}

TEST(TrackManagerTest, UnrelatedFrameIsUnregisteredAndTracksRestart) {
  const SyntheticScene scene = StaticScene();
  RegistrationOptions options;
  options.max_features = 800;
  TrackManager tracks(options);
  for (int t = 0; t < 4; ++t) tracks.Process(scene.Render(t).image);
  EXPECT_EQ(tracks.chain_depth(), 3);
  const cv::Mat noise = SyntheticScene::Texture({480, 360}, 99, 1.0);
  RegistrationResult r = tracks.Process(noise);
  EXPECT_FALSE(r.registered);
  EXPECT_FALSE(r.failure.empty());
  EXPECT_EQ(r.H_curr_from_prev, Homography::eye());
  EXPECT_EQ(tracks.chain_depth(), 0);
  for (int i = 0; i < tracks.size(); ++i) EXPECT_EQ(tracks.length(i), 0);
  // The next frame is unrelated to the noise frame again; the one after
  // registers from the restarted tracks.
  r = tracks.Process(scene.Render(4).image);
  EXPECT_FALSE(r.registered);
  r = tracks.Process(scene.Render(5).image);
  ASSERT_TRUE(r.registered) << r.failure;
  EXPECT_LT(CornerError(r.H_curr_from_prev, scene.Render(5).H_curr_from_prev, {480, 360}), 0.1);
  EXPECT_EQ(tracks.chain_depth(), 1);
}

TEST(TrackManagerTest, FlatFramesResetAndSizeChanges) {
  RegistrationOptions options;
  TrackManager tracks(options);
  const cv::Mat flat(200, 300, CV_8UC1, cv::Scalar(90));
  EXPECT_FALSE(tracks.Process(flat).registered);
  EXPECT_EQ(tracks.size(), 0);
  RegistrationResult r = tracks.Process(flat);
  EXPECT_FALSE(r.registered);
  EXPECT_EQ(r.failure, "no live tracks");
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(std::isfinite(r.H_curr_from_prev.val[i]));

  const SyntheticScene scene = StaticScene();
  tracks.Process(scene.Render(0).image);
  EXPECT_GT(tracks.size(), 100);
  EXPECT_TRUE(tracks.Process(scene.Render(1).image).registered);
  tracks.Reset();
  EXPECT_EQ(tracks.size(), 0);
  EXPECT_FALSE(tracks.Process(scene.Render(2).image).registered);
  EXPECT_TRUE(tracks.Process(scene.Render(3).image).registered);
  // A different frame size restarts like Reset().
  cv::Mat smaller = scene.Render(4).image(cv::Rect(0, 0, 400, 300)).clone();
  EXPECT_FALSE(tracks.Process(smaller).registered);
  EXPECT_THROW(tracks.Process(cv::Mat(10, 10, CV_32F)), InternalError);
}

// Around a hint (mapped into the next frame), new corners may come as close
// as dense_min_distance_px; elsewhere they keep min_distance_px (up to the
// subpixel refinement's shift, hence the slack). Dense-born tracks stay out
// of the homography fit, which stays as accurate.
TEST(TrackManagerTest, DenseHintsAllowCloserCornersOnlyNearThem) {
  const SyntheticScene scene = StaticScene();
  RegistrationOptions options;
  options.max_features = 4000;
  options.min_distance_px = 6;
  options.dense_min_distance_px = 2;
  options.dense_margin_px = 10;
  options.dense_tile_px = 16;
  options.dense_max_features = 150;
  TrackManager tracks(options);
  const std::vector<cv::Point2f> hints = {{200.f, 150.f}, {350.5f, 260.f}};
  // Tile rounding of the margin box, plus the crop's border.
  const double reach = options.dense_margin_px + options.dense_tile_px + options.border_px;
  const double slack = 1.5;
  int dense_corners = 0, close_near = 0, close_far = 0, most_dense = 0;
  // New corners on a track: closer to it than dense_min_distance_px less the
  // slack. The selection keeps that distance everywhere; the subpixel
  // refinement can still pull a corner onto a neighbouring track's feature
  // (18 pairs for 150 dense corners here). A dense pass blind to the
  // blockers in part of each crop gives 62.
  int too_close = 0;
  std::vector<double> errors;
  for (int t = 0; t < 20; ++t) {
    const auto frame = scene.Render(t);
    const RegistrationResult r = tracks.Process(frame.image);
    if (t > 0) {
      ASSERT_TRUE(r.registered) << r.failure;
      errors.push_back(CornerError(r.H_curr_from_prev, frame.H_curr_from_prev, frame.image.size()));
    }
    int dense_live = 0;
    for (int i = 0; i < tracks.size(); ++i) dense_live += tracks.dense_born(i);
    EXPECT_LE(dense_live, options.dense_max_features);
    EXPECT_LE(tracks.size() - dense_live, options.max_features);
    most_dense = std::max(most_dense, dense_live);
    if (t >= 1) {
      dense_corners += tracks.timings().dense_detected;
      std::vector<cv::Point2d> mapped;
      for (const auto& h : hints) mapped.push_back(Apply(r.H_curr_from_prev, cv::Point2d(h)));
      auto near_hint = [&](cv::Point2f p) {
        for (const auto& m : mapped)
          if (std::abs(p.x - m.x) <= reach && std::abs(p.y - m.y) <= reach) return true;
        return false;
      };
      for (int i = 0; i < tracks.size(); ++i) {
        if (tracks.length(i) != 0) continue;  // only this frame's corners
        for (int j = 0; j < tracks.size(); ++j) {
          if (j == i) continue;
          const double d = cv::norm(tracks.position(i) - tracks.position(j));
          too_close += d < options.dense_min_distance_px - slack;
          if (d >= options.min_distance_px - slack) continue;
          ++(near_hint(tracks.position(i)) ? close_near : close_far);
        }
      }
    } else {
      EXPECT_EQ(tracks.timings().dense_detected, 0);  // no hints yet
    }
    tracks.SetDenseHints(hints);
  }
  EXPECT_GT(dense_corners, 20);
  EXPECT_EQ(most_dense, options.dense_max_features);  // the cap is reached
  EXPECT_GT(close_near, 20);
  EXPECT_LE(close_far * 20, close_near);
  EXPECT_LE(too_close * 4, dense_corners);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.05);
  EXPECT_LT(errors.back(), 0.2);
}

// A jam of slow vehicles (0.4 px/frame, below the 1 px RANSAC threshold)
// covering a large part of the view: one frame step cannot tell them from
// the ground, ten frames can. With the ground-plane test their tracks stay
// out of the fit and the homography keeps to the true camera motion;
// without it they pull the fit towards their own motion.
TEST(TrackManagerTest, SlowVehiclesLeaveTheFitThroughTheGroundPlaneTest) {
  std::vector<testing::SceneVehicle> jam;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 9; ++col)
      jam.push_back({{240.0 + 48 * col, 250.0 + 48 * row}, {0.4, 0.0}, {40, 20}});
  const SyntheticScene scene(SyntheticScene::Texture({900, 700}, 3), {480, 360}, {1.3, -0.7},
                             0.002, 1.001, jam);
  auto run = [&](int plane_test_frames, double* off_plane_on_vehicles,
                 double* off_plane_on_ground) {
    RegistrationOptions options;
    options.max_features = 2500;
    options.plane_test_frames = plane_test_frames;
    TrackManager tracks(options);
    std::vector<double> errors;
    int vehicle_tracks = 0, vehicle_off = 0, ground_tracks = 0, ground_off = 0;
    for (int t = 0; t < 40; ++t) {
      const auto frame = scene.Render(t);
      const RegistrationResult r = tracks.Process(frame.image);
      if (t == 0) continue;
      EXPECT_TRUE(r.registered) << "frame " << t << ": " << r.failure;
      if (t < 20) continue;
      errors.push_back(CornerError(r.H_curr_from_prev, frame.H_curr_from_prev, frame.image.size()));
      for (int i = 0; i < tracks.size(); ++i) {
        if (tracks.length(i) < options.plane_test_frames) continue;
        const cv::Point2d p(tracks.position(i));
        bool on_vehicle = false, near_vehicle = false;
        for (const cv::Point2d& c : frame.vehicle_centres) {
          const cv::Point2d d = p - c;
          on_vehicle |= std::abs(d.x) < 17 && std::abs(d.y) < 7;
          near_vehicle |= std::abs(d.x) < 26 && std::abs(d.y) < 14;
        }
        if (on_vehicle) {
          ++vehicle_tracks;
          vehicle_off += tracks.off_plane(i);
        } else if (!near_vehicle) {
          ++ground_tracks;
          ground_off += tracks.off_plane(i);
        }
      }
    }
    if (off_plane_on_vehicles != nullptr) {
      *off_plane_on_vehicles = static_cast<double>(vehicle_off) / std::max(1, vehicle_tracks);
      *off_plane_on_ground = static_cast<double>(ground_off) / std::max(1, ground_tracks);
    }
    std::sort(errors.begin(), errors.end());
    return errors[errors.size() / 2];
  };
  double on_vehicles = 0, on_ground = 1;
  const double with_test = run(10, &on_vehicles, &on_ground);
  const double without_test = run(0, nullptr, nullptr);
  EXPECT_LT(with_test, 0.05);
  EXPECT_GT(without_test, 3 * with_test);
  EXPECT_GT(on_vehicles, 0.9);
  EXPECT_LT(on_ground, 0.05);
}

// On two threads the new frame's pyramid is built alongside its corner
// response, and the ground-plane test runs beside the search for new
// corners: the tracks, their ground-plane flags and the homographies are
// exactly those of one thread, with moving vehicles and the dense pass on.
TEST(TrackManagerTest, TwoThreadsGiveTheTracksOfOne) {
  std::vector<testing::SceneVehicle> cars;
  for (int i = 0; i < 6; ++i)
    cars.push_back({{150.0 + 90 * i, 200.0 + 25 * i}, {1.5, 0.4}, {30, 14}});
  const SyntheticScene scene(SyntheticScene::Texture({900, 700}, 3), {480, 360}, {1.3, -0.7}, 0.002,
                             1.001, cars);
  const int threads_before = cv::getNumThreads();
  struct Frame {
    RegistrationResult result;
    std::vector<int64_t> ids;
    std::vector<cv::Point2f> positions;
    std::vector<bool> off_plane;
    int dense_detected = 0;
  };
  auto run = [&](int threads) {
    RegistrationOptions options;
    options.max_features = 1500;
    options.dense_min_distance_px = 2;
    options.threads = threads;
    TrackManager tracks(options);
    std::vector<Frame> frames;
    for (int t = 0; t < 16; ++t) {
      Frame f;
      f.result = tracks.Process(scene.Render(t).image);
      f.dense_detected = tracks.timings().dense_detected;
      std::vector<cv::Point2f> hints;
      for (int i = 0; i < tracks.size(); ++i) {
        f.ids.push_back(tracks.id(i));
        f.positions.push_back(tracks.position(i));
        f.off_plane.push_back(tracks.off_plane(i));
        if (tracks.off_plane(i)) hints.push_back(tracks.position(i));
      }
      tracks.SetDenseHints(hints);
      frames.push_back(f);
    }
    return frames;
  };
  const std::vector<Frame> one = run(1);
  const std::vector<Frame> two = run(2);
  cv::setNumThreads(threads_before);
  ASSERT_EQ(one.size(), two.size());
  int off_plane = 0, dense = 0;
  for (size_t t = 0; t < one.size(); ++t) {
    dense += one[t].dense_detected;
    EXPECT_EQ(one[t].result.registered, two[t].result.registered) << "frame " << t;
    EXPECT_EQ(
        cv::norm(one[t].result.H_curr_from_prev, two[t].result.H_curr_from_prev, cv::NORM_INF), 0.0)
        << "frame " << t;
    EXPECT_EQ(one[t].ids, two[t].ids) << "frame " << t;
    EXPECT_EQ(one[t].positions, two[t].positions) << "frame " << t;
    EXPECT_EQ(one[t].off_plane, two[t].off_plane) << "frame " << t;
    off_plane +=
        static_cast<int>(std::count(one[t].off_plane.begin(), one[t].off_plane.end(), true));
  }
  EXPECT_TRUE(one.back().result.registered);
  EXPECT_GT(off_plane, 0);  // the vehicles' tracks leave the plane
  EXPECT_GT(dense, 0);      // and the dense pass runs around them
}

TEST(TrackManagerTest, OptionsAreChecked) {
  RegistrationOptions options;
  options.dense_min_distance_px = options.min_distance_px + 1;
  EXPECT_THROW(TrackManager{options}, Error);
  options = {};
  options.lk_window = 10;
  EXPECT_THROW(TrackManager{options}, Error);
  options = {};
  options.max_fb_error_px = -1;
  EXPECT_THROW(TrackManager{options}, Error);
  options = {};
  options.plane_test_frames = options.history_frames;
  EXPECT_THROW(TrackManager{options}, Error);
}

}  // namespace
}  // namespace aerostack
