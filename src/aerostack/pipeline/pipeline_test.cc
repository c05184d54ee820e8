// End-to-end tests of the pipeline on simulated clips with exact ground
// truth: the metrics stay above floors that a broken stage would fail, and
// the output is identical for 1 and N threads.
#include "aerostack/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <cmath>

#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/simulation/simulator.h"

namespace aerostack {
namespace {

struct Clip {
  std::vector<cv::Mat> frames;
  GroundTruth gt;
};

Clip Simulate(const std::string& preset, int frames, int seed) {
  SimulationOptions options;
  options.preset = preset;
  options.frames = frames;
  options.seed = seed;
  options.width = 960;
  options.height = 540;
  Simulator sim(options);
  Clip clip;
  SimulatedFrame f;
  while (sim.Next(&f)) {
    clip.frames.push_back(f.image.clone());
    for (const auto& o : f.objects)
      if (o.moving) clip.gt.objects.push_back(o.gt);
  }
  return clip;
}

std::vector<FrameDetections> RunClip(const PipelineConfig& config, const Clip& clip) {
  Pipeline pipeline(config);
  std::vector<FrameDetections> out;
  FrameResult result;
  for (const auto& frame : clip.frames) {
    pipeline.Process(frame, &result);
    out.push_back({result.frame, result.detections});
  }
  return out;
}

EvaluationResult Score(const Clip& clip, const std::vector<FrameDetections>& dets) {
  return EvaluateSequence(EvaluationOptions{}, clip.gt, dets).result;
}

// On `calm`, the segmentation's accuracy target (f >= 0.90).
TEST(Pipeline, SegmentationOnCalmClipIsAccurateAndThreadIndependent) {
  const Clip clip = Simulate("calm", 120, 5);
  PipelineConfig config;
  config.pipeline.stacking = StackingMode::kMedian;
  config.pipeline.threads = 1;
  const auto one = RunClip(config, clip);
  config.pipeline.threads = 2;
  const auto two = RunClip(config, clip);
  ASSERT_EQ(one.size(), two.size());
  for (size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one[i].detections.size(), two[i].detections.size()) << "frame " << i;
    for (size_t j = 0; j < one[i].detections.size(); ++j) {
      EXPECT_EQ(one[i].detections[j].box, two[i].detections[j].box) << "frame " << i;
    }
  }
  const EvaluationResult r = Score(clip, one);
  std::printf("calm segmentation median stacking: P %.3f R %.3f f %.3f\n", r.precision, r.recall,
              r.f_score);
  EXPECT_GE(r.f_score, 0.90) << "tp " << r.tp << " fp " << r.fp << " fn " << r.fn;
}

TEST(Pipeline, EveryMethodRunsOnUrban) {
  const Clip clip = Simulate("urban", 120, 5);
  struct Floor {
    DetectionMethod method;
    double recall, precision;  // measured on this clip: see the comments
  };
  // segmentation R 0.76 P 0.90; detector R 0.74 P 0.95; baseline R 0.22 P 0.08.
  for (const Floor& f : {Floor{DetectionMethod::kSegmentation, 0.6, 0.6},
                         Floor{DetectionMethod::kDetector, 0.6, 0.8},
                         Floor{DetectionMethod::kBaselineDiff, 0.15, 0.04}}) {
    PipelineConfig config;
    config.pipeline.method = f.method;
    const EvaluationResult r = Score(clip, RunClip(config, clip));
    std::printf("urban %s: P %.3f R %.3f f %.3f\n", std::string(ToString(f.method)).c_str(),
                r.precision, r.recall, r.f_score);
    // A broken stage gives recall 0 (nothing found) or precision near 0.
    EXPECT_GT(r.recall, f.recall) << ToString(f.method);
    EXPECT_GT(r.precision, f.precision) << ToString(f.method);
  }
}

// The dense corner pass (registration.dense_min_distance_px = -1) stays on
// for the detector and goes off for the segmentation, unless set.
TEST(Pipeline, DenseCornersFollowTheMethodUnlessSet) {
  PipelineConfig config;
  config.pipeline.method = DetectionMethod::kDetector;
  EXPECT_EQ(Pipeline(config).config().registration.DenseMinDistance(),
            config.registration.min_distance_px - 1);
  config.pipeline.method = DetectionMethod::kSegmentation;
  EXPECT_EQ(Pipeline(config).config().registration.DenseMinDistance(), 0);
  config.registration.dense_min_distance_px = 2;
  EXPECT_EQ(Pipeline(config).config().registration.DenseMinDistance(), 2);
}

// Streak removal in stacks (stacking.streak_radius_m = -1) is on for the
// segmentation and off for the detector, unless set.
TEST(Pipeline, StreakRemovalFollowsTheMethodUnlessSet) {
  PipelineConfig config;
  config.pipeline.method = DetectionMethod::kSegmentation;
  EXPECT_EQ(Pipeline(config).config().stacking.StreakRadiusPx(),
            std::lround(kSegmentationStreakRadiusM / config.pipeline.gsd_m_per_px));
  config.pipeline.method = DetectionMethod::kDetector;
  EXPECT_EQ(Pipeline(config).config().stacking.StreakRadiusPx(), 0);
  config.stacking.streak_radius_m = 6;
  EXPECT_EQ(Pipeline(config).config().stacking.StreakRadiusPx(), 20);
}

}  // namespace
}  // namespace aerostack
