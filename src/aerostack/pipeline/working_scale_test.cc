// The working scale: coordinates found on the resampled frame map back to the
// input exactly (hand-computed cases), a simulated clip of fine GSD is
// detected as well through the working scale as at its own resolution,
// against the simulator's exact ground truth, and on real low-UAV footage the
// camera motion found at the working scale follows the clip's independent
// background-only homographies.
#include "aerostack/pipeline/working_scale.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/io/homography_io.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/statistics.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

constexpr double kTol = 1e-9;

TEST(WorkingScale, GsdAndScaleFollowTheOptions) {
  PipelineOptions o;
  o.gsd_m_per_px = 0.05;
  o.working_gsd_m_per_px = 0.25;
  EXPECT_DOUBLE_EQ(WorkingGsd(o), 0.25);
  EXPECT_DOUBLE_EQ(WorkingScale(o), 0.2);
  o.gsd_m_per_px = 0.3;  // coarser than the working GSD: as it is
  EXPECT_DOUBLE_EQ(WorkingGsd(o), 0.3);
  EXPECT_DOUBLE_EQ(WorkingScale(o), 1.0);
  o.gsd_m_per_px = 0.05;
  o.working_gsd_m_per_px = 0;  // never resample
  EXPECT_DOUBLE_EQ(WorkingScale(o), 1.0);
}

TEST(WorkingScale, MapToInputScalesEveryCoordinate) {
  FrameResult r;
  Detection input;
  input.box = {10, 20, 4, 6};
  r.detections.push_back(input);
  MotionFrame& m = r.motion;
  m.H_curr_from_prev = Homography(1, 0, 2, 0, 1, -3, 0, 0, 1);  // a shift by (2, -3)
  m.stationary = {{1, 1}};
  m.vectors.push_back({.position = {5, 7}, .velocity = {1, -2}});
  MotionCluster c;
  c.box = {1, 2, 3, 4};
  c.velocity = {0.5, 0.25};
  c.oriented = {.center = {4, 4}, .length = 10, .width = 2, .angle_rad = 0.3};
  c.roi = c.oriented;
  c.roi_box = {0, 0, 8, 8};
  m.clusters.push_back(c);
  PatchInfo patch;
  patch.image_from_patch = Affine2(0, -1, 30, 1, 0, 40);
  r.patches.push_back(patch);

  const double sx = 5, sy = 4;
  MapToInput(sx, sy, &r);
  const Box& d = r.detections[0].box;
  EXPECT_NEAR(d.x, 50, kTol);
  EXPECT_NEAR(d.y, 80, kTol);
  EXPECT_NEAR(d.w, 20, kTol);
  EXPECT_NEAR(d.h, 24, kTol);
  // The shift by (2, -3) working px is a shift by (10, -12) input px.
  const cv::Point2d q = Apply(m.H_curr_from_prev, cv::Point2d(100, 100));
  EXPECT_NEAR(q.x, 110, kTol);
  EXPECT_NEAR(q.y, 88, kTol);
  EXPECT_NEAR(m.stationary[0].x, 5, kTol);
  EXPECT_NEAR(m.vectors[0].position.y, 28, kTol);
  EXPECT_NEAR(m.vectors[0].velocity.x, 5, kTol);
  EXPECT_NEAR(m.vectors[0].velocity.y, -8, kTol);
  EXPECT_NEAR(m.clusters[0].box.h, 16, kTol);
  EXPECT_NEAR(m.clusters[0].oriented.center.x, 20, kTol);
  EXPECT_NEAR(m.clusters[0].oriented.length, 45, kTol);  // mean scale 4.5
  EXPECT_NEAR(m.clusters[0].oriented.angle_rad, 0.3, kTol);
  EXPECT_NEAR(m.clusters[0].roi_box.w, 40, kTol);
  // Patch point (1, 2) is working point (28, 41), input point (140, 164).
  const cv::Point2d p = Apply(r.patches[0].image_from_patch, cv::Point2d(1, 2));
  EXPECT_NEAR(p.x, 140, kTol);
  EXPECT_NEAR(p.y, 164, kTol);
}

EvaluationResult RunSimulated(const SimulationOptions& sim, double working_gsd,
                              cv::Size* working_size) {
  PipelineConfig config;
  config.pipeline.gsd_m_per_px = sim.gsd_m_per_px;
  config.pipeline.fps = sim.fps;
  config.pipeline.stacking = StackingMode::kOff;
  config.pipeline.working_gsd_m_per_px = working_gsd;
  config.pipeline.threads = 1;
  Simulator simulator(sim);
  Pipeline pipeline(config);
  GroundTruth gt;
  std::vector<FrameDetections> detections;
  SimulatedFrame f;
  FrameResult result;
  while (simulator.Next(&f)) {
    for (const auto& o : f.objects)
      if (o.moving) gt.objects.push_back(o.gt);
    pipeline.Process(f.image, &result);
    detections.push_back({result.frame, result.detections});
  }
  *working_size = result.working_frame.size();
  return EvaluateSequence(EvaluationOptions{}, gt, detections).result;
}

// A calm clip at 0.15 m/px (cars ~30 px long), processed at its own
// resolution with the stages sized for 0.15 m/px, and resampled to 0.3 m/px.
TEST(WorkingScale, FineFootageIsDetectedAtTheWorkingScale) {
  SimulationOptions sim;
  sim.preset = "calm";
  sim.frames = 80;
  sim.seed = 3;
  sim.width = 960;
  sim.height = 540;
  sim.gsd_m_per_px = 0.15;
  cv::Size native_size, working_size;
  const EvaluationResult native = RunSimulated(sim, 0, &native_size);
  const EvaluationResult working = RunSimulated(sim, 0.3, &working_size);
  EXPECT_EQ(native_size, cv::Size(960, 540));
  EXPECT_EQ(working_size, cv::Size(480, 270));
  std::printf("f native %.3f (P %.3f R %.3f), working scale %.3f (P %.3f R %.3f)\n",
              native.f_score, native.precision, native.recall, working.f_score,
              working.precision, working.recall);
  EXPECT_GT(working.f_score, 0.7);
  EXPECT_GT(working.f_score, native.f_score - 0.1);
}

// Worst distance between where two homographies put the image corners and
// centre, input px.
double WorstPointError(const Homography& A, const Homography& B, cv::Size size) {
  std::vector<cv::Point2d> a = MappedCorners(A, size.width, size.height);
  std::vector<cv::Point2d> b = MappedCorners(B, size.width, size.height);
  const cv::Point2d centre(0.5 * size.width, 0.5 * size.height);
  a.push_back(Apply(A, centre));
  b.push_back(Apply(B, centre));
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, cv::norm(a[i] - b[i]));
  return worst;
}

// UAVDT M0703 (1024x540, cars ~78 px long: 0.058 m/px) through the
// pipeline: resampled to the default working scale of 0.2 m/px (297x157),
// where the cars are ~23 px long and most of the intersection's traffic
// moves by less than the 1 px RANSAC threshold per frame. The camera motion, mapped
// back to input pixels, is compared over the first 300 frames with the
// clip's homographies, fitted on background features only (median inlier
// error 0.07 px), per frame and chained over 10 frames.
TEST(WorkingScale, RealLowUavCameraMotionFollowsTheGround) {
  const auto video = testing::SharedDataPath("data/uavdt/M0703/video.mp4");
  const auto truth_file = testing::SharedDataPath("data/uavdt/M0703/homographies.txt");
  if (!video || !truth_file) GTEST_SKIP() << "../shared/data/uavdt/M0703 not found";
  const std::map<int, Homography> truth = ReadHomographies(*truth_file);
  PipelineConfig config;
  config.pipeline.gsd_m_per_px = 0.058;
  config.pipeline.fps = 30;
  config.pipeline.stacking = StackingMode::kOff;
  config.pipeline.threads = 1;
  Pipeline pipeline(config);
  auto source = FrameSource::Open(*video);
  std::vector<Homography> estimated;
  cv::Mat gray;
  FrameResult result;
  cv::Size size;
  while (estimated.size() < 300 && source->Read(&gray)) {
    size = gray.size();
    pipeline.Process(gray, &result);
    if (result.frame > 0) {
      ASSERT_TRUE(result.motion.registered) << "frame " << result.frame;
    }
    estimated.push_back(result.frame > 0 ? result.motion.H_curr_from_prev : Homography::eye());
  }
  ASSERT_EQ(estimated.size(), 300u);
  std::vector<double> step_errors, chained_errors;
  for (int t = 1; t < 300; ++t) {
    step_errors.push_back(WorstPointError(estimated[t], truth.at(t), size));
    if (t < 10) continue;
    Homography A = Homography::eye(), B = Homography::eye();
    for (int k = t - 9; k <= t; ++k) {
      A = estimated[k] * A;
      B = truth.at(k) * B;
    }
    chained_errors.push_back(WorstPointError(A, B, size));
  }
  const double step = Median(&step_errors), chained = Median(&chained_errors);
  std::printf("M0703 at the working scale: worst corner or centre error against the background "
              "homographies, median over frames: %.3f px per frame, %.3f px over 10 frames\n",
              step, chained);
  // Measured 0.29 and 3.0 px; without the ground-plane test
  // (registration.plane_test_frames = 0) the slow traffic pulls the fit to
  // 2.2 and 21 px. Bounds: a seventh of the 1 px RANSAC threshold at the
  // working scale (3.4 input px) per frame, and over 10 frames less than the
  // 8 px a car at 5 km/h moves.
  EXPECT_LT(step, 0.5);
  EXPECT_LT(chained, 5.0);
}

}  // namespace
}  // namespace aerostack
