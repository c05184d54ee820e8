// The overlapped halves (stage_overlap.h) give, frame for frame and bit for
// bit, what frame-by-frame Pipeline::Process gives: the oracle is a second
// pipeline with the same config run sequentially on the same frames.
#include "aerostack/pipeline/stage_overlap.h"

#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include "aerostack/simulation/simulator.h"

namespace aerostack {
namespace {

std::vector<cv::Mat> Simulate(const std::string& preset, int frames) {
  SimulationOptions options;
  options.preset = preset;
  options.frames = frames;
  options.seed = 3;
  options.width = 960;
  options.height = 540;
  return RenderClip(options).frames;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every field a user sees, compared exactly.
void ExpectSame(const FrameResult& a, const FrameResult& b) {
  SCOPED_TRACE("frame " + std::to_string(a.frame));
  ASSERT_EQ(a.frame, b.frame);
  EXPECT_TRUE(SameBits(a.time_s, b.time_s));
  const MotionFrame& ma = a.motion;
  const MotionFrame& mb = b.motion;
  ASSERT_EQ(ma.registered, mb.registered);
  for (int i = 0; i < 9; ++i)
    EXPECT_TRUE(SameBits(ma.H_curr_from_prev.val[i], mb.H_curr_from_prev.val[i]));
  EXPECT_EQ(ma.tracked_features, mb.tracked_features);
  EXPECT_EQ(ma.homography_inliers, mb.homography_inliers);
  EXPECT_EQ(ma.stationary, mb.stationary);
  ASSERT_EQ(ma.vectors.size(), mb.vectors.size());
  for (size_t i = 0; i < ma.vectors.size(); ++i) {
    EXPECT_EQ(ma.vectors[i].track_id, mb.vectors[i].track_id);
    EXPECT_EQ(ma.vectors[i].position, mb.vectors[i].position);
    EXPECT_EQ(ma.vectors[i].velocity, mb.vectors[i].velocity);
    EXPECT_EQ(ma.vectors[i].cluster, mb.vectors[i].cluster);
  }
  ASSERT_EQ(ma.clusters.size(), mb.clusters.size());
  for (size_t i = 0; i < ma.clusters.size(); ++i) {
    EXPECT_EQ(ma.clusters[i].members, mb.clusters[i].members);
    EXPECT_EQ(ma.clusters[i].roi_box, mb.clusters[i].roi_box);
  }
  ASSERT_EQ(a.detections.size(), b.detections.size());
  for (size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(a.detections[i].box, b.detections[i].box);
    EXPECT_TRUE(SameBits(a.detections[i].score, b.detections[i].score));
    EXPECT_EQ(a.detections[i].source, b.detections[i].source);
    EXPECT_EQ(a.detections[i].stack_id, b.detections[i].stack_id);
  }
  ASSERT_EQ(a.patches.size(), b.patches.size());
  for (size_t i = 0; i < a.patches.size(); ++i) {
    EXPECT_EQ(a.patches[i].source, b.patches[i].source);
    EXPECT_EQ(a.patches[i].stack_id, b.patches[i].stack_id);
    EXPECT_EQ(a.patches[i].size, b.patches[i].size);
  }
  EXPECT_EQ(a.stacked_patches, b.stacked_patches);
}

void ExpectOverlapMatchesSequential(PipelineConfig config, const std::vector<cv::Mat>& frames) {
  config.pipeline.threads = 2;
  Pipeline sequential(config);
  std::vector<FrameResult> expected(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) sequential.Process(frames[i], &expected[i]);

  Pipeline overlapped(config);
  StageOverlap stages(&overlapped);
  ASSERT_TRUE(stages.overlapping());
  size_t read = 0;
  const StageOverlap::ReadFn next = [&](cv::Mat* frame, int*, double*) {
    if (read == frames.size()) return false;
    *frame = frames[read++];
    return true;
  };
  cv::Mat frame;
  FrameResult result;
  size_t got = 0;
  while (stages.Next(next, &frame, &result)) {
    ASSERT_LT(got, frames.size());
    EXPECT_EQ(frame.data, frames[got].data) << "the image handed out is the frame's own";
    ExpectSame(result, expected[got]);
    ++got;
  }
  EXPECT_EQ(got, frames.size());
  EXPECT_FALSE(stages.Next(next, &frame, &result));
}

// The detector uses the dense corner pass, whose hints are the previous
// frame's motion vectors: the one data dependency between frames of the
// motion half. A blank frame in the middle is unregistered (tracks and
// stacks restart).
TEST(StageOverlap, DetectorWithMedianStacksMatchesFrameByFrame) {
  std::vector<cv::Mat> frames = Simulate("urban", 50);
  frames[20] = cv::Mat(frames[20].size(), CV_8UC1, cv::Scalar(128));
  PipelineConfig config;
  config.pipeline.method = DetectionMethod::kDetector;
  config.pipeline.stacking = StackingMode::kMedian;
  ASSERT_GT(Pipeline(config).config().registration.DenseMinDistance(), 0);
  ExpectOverlapMatchesSequential(config, frames);
}

TEST(StageOverlap, SegmentationAndBaselineMatchFrameByFrame) {
  const std::vector<cv::Mat> frames = Simulate("dense", 30);
  PipelineConfig config;
  config.pipeline.method = DetectionMethod::kSegmentation;
  config.pipeline.stacking = StackingMode::kMedian;
  ExpectOverlapMatchesSequential(config, frames);
  config.pipeline.method = DetectionMethod::kBaselineDiff;
  config.pipeline.stacking = StackingMode::kOff;
  ExpectOverlapMatchesSequential(config, frames);
}

TEST(StageOverlap, OneThreadOrOffRunsFrameByFrame) {
  PipelineConfig config;
  EXPECT_TRUE(StageOverlap::Overlaps(config));
  config.pipeline.threads = 1;
  EXPECT_FALSE(StageOverlap::Overlaps(config));
  config.pipeline.threads = 0;
  config.registration.threads = 2;
  EXPECT_FALSE(StageOverlap::Overlaps(config));
  config.registration.threads = 0;
  config.pipeline.overlap_stages = false;
  EXPECT_FALSE(StageOverlap::Overlaps(config));
}

// A failing read surfaces from Next() after the frames read before it are
// out, as with frame-by-frame processing.
TEST(StageOverlap, ReaderErrorComesAfterEarlierFrames) {
  const std::vector<cv::Mat> frames = Simulate("calm", 6);
  PipelineConfig config;
  config.pipeline.threads = 2;
  Pipeline pipeline(config);
  StageOverlap stages(&pipeline);
  size_t read = 0;
  const StageOverlap::ReadFn next = [&](cv::Mat* frame, int*, double*) {
    if (read == 4) throw std::runtime_error("broken input");
    *frame = frames[read++];
    return true;
  };
  cv::Mat frame;
  FrameResult result;
  int got = 0;
  try {
    while (stages.Next(next, &frame, &result)) ++got;
    FAIL() << "no error";
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(got, 4);
}

}  // namespace
}  // namespace aerostack
