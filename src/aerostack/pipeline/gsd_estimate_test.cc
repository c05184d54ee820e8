// The GSD estimate against the simulator's exact GSD: simulated traffic at
// two ground sampling distances is estimated from its first frames within
// most of one ladder step, and footage without moving vehicles gives no estimate.
#include "aerostack/pipeline/gsd_estimate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "aerostack/simulation/simulator.h"

namespace aerostack {
namespace {

std::vector<cv::Mat> SimulatedFrames(double gsd, int frames) {
  SimulationOptions sim;
  sim.preset = "urban";
  sim.seed = 1;
  sim.width = 1280;
  sim.height = 720;
  sim.frames = frames;
  sim.gsd_m_per_px = gsd;
  return RenderClip(sim).frames;
}

PipelineConfig BaseConfig() {
  PipelineConfig config;
  config.pipeline.fps = 25;
  config.pipeline.threads = 1;
  return config;
}

// The estimate aims at 20 %. On this clip it measures +6.9 % at 0.15 m/px
// and +31 % (0.392) at 0.3 m/px with the shipped detector, whose degraded
// training copies widen the sizes it answers to (docs/measurements.md, GSD
// estimation). The bound is 80 % of one coarse ladder step (x1.41) on a log
// scale, a ratio within [0.76, 1.32]: it catches an estimate a whole step
// off, not the last few percent.
TEST(GsdEstimate, FindsTheSimulatorsGsdWithinMostOfOneLadderStep) {
  GsdEstimateOptions options;
  for (double gsd : {0.15, 0.3}) {
    const GsdEstimate e = EstimateGsd(options, BaseConfig(), SimulatedFrames(gsd, options.frames));
    ASSERT_TRUE(e.success) << e.message;
    EXPECT_LT(std::fabs(std::log(e.gsd_m_per_px / gsd)), 0.8 * std::log(options.ratio))
        << "true " << gsd << ": " << e.message;
    EXPECT_GE(e.detections, options.min_detections);
    // The fine ladder spans one coarse step on either side of the best
    // coarse hypothesis, and the estimate lies inside it.
    ASSERT_EQ(e.fine.size(), static_cast<size_t>(2 * options.fine_steps + 1));
    EXPECT_GE(e.gsd_m_per_px, e.fine.front().hypothesis_m_per_px);
    EXPECT_LE(e.gsd_m_per_px, e.fine.back().hypothesis_m_per_px);
  }
}

TEST(GsdEstimate, FootageWithoutMovingVehiclesGivesNoEstimate) {
  // A static textured scene: every frame the same, nothing moves.
  cv::Mat scene(360, 640, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(scene, cv::RNG::UNIFORM, 60, 200);
  cv::GaussianBlur(scene, scene, cv::Size(0, 0), 2.0);
  GsdEstimateOptions options;
  options.frames = 20;
  const std::vector<cv::Mat> frames(options.frames, scene);
  const GsdEstimate e = EstimateGsd(options, BaseConfig(), frames);
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.gsd_m_per_px, 0);
  EXPECT_NE(e.message.find("too few moving vehicles"), std::string::npos) << e.message;
  // Footage shorter than min_frames is not searched at all.
  const GsdEstimate short_clip =
      EstimateGsd(options, BaseConfig(), std::vector<cv::Mat>(options.min_frames - 1, scene));
  EXPECT_FALSE(short_clip.success);
  EXPECT_TRUE(short_clip.ladder.empty());
  EXPECT_NE(short_clip.message.find("too few for an estimate"), std::string::npos)
      << short_clip.message;
}

}  // namespace
}  // namespace aerostack
