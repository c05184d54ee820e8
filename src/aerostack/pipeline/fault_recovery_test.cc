// Degenerate video: for every fault the simulator can inject
// (simulation/simulator.h), the pipeline must not throw, must not produce
// NaN or out-of-image boxes or homographies, must mark frames that cannot be
// related to their predecessor (black, uniform, scene cut) unregistered, must
// not claim a registration that disagrees with the exact simulator motion,
// and must find the vehicles again soon after the fault.
//
// "Frames until recall is back": the first frame t after the fault from which
// the recall over the window [t, t + kWindow) is at least kRecoveredShare of
// the recall of the same pipeline on the fault-free clip (same seed) over the
// same window. (The recall before the fault is no fair reference: vehicles
// enter and leave, so the frames after the fault are a different scene.) The
// bench also prints recovery against the pre-fault recall. The exact
// figures per fault are printed by bench/fault_recovery_bench.cc; the bound
// here (kMaxRecoveryFrames) is generous so that only a pipeline that does
// not recover (or takes several times the stack depth) fails.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/pipeline/pipeline.h"
#include "aerostack/simulation/simulator.h"

namespace aerostack {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 360;
constexpr int kFrames = 130;
constexpr int kFaultStart = 60;
constexpr int kFaultFrames = 5;
constexpr int kWarmup = 20;  // frames before tracks and stacks are set up
constexpr int kWindow = 10;  // sliding recall window, frames
constexpr double kRecoveredShare = 0.8;
constexpr int kMaxRecoveryFrames = 30;
// A registered frame's homography may not move an image corner further than
// this from where the exact simulator motion puts it. Measured worst case
// 5.5 px (the first frames after a black fault, bench/fault_recovery_bench);
// a homography estimated from a black frame or across a cut is off by
// hundreds of px.
constexpr double kMaxCornerErrorPx = 8.0;

SimulatedClip SimulateFault(const std::string& fault) {
  SimulationOptions options;
  options.preset = "urban";
  options.width = kWidth;
  options.height = kHeight;
  options.frames = kFrames;
  options.seed = 3;
  options.fault = fault;
  options.fault_start = kFaultStart;
  options.fault_frames = kFaultFrames;
  return RenderClip(options);
}

double MaxCornerError(const Homography& a, const Homography& b) {
  const auto ca = MappedCorners(a, kWidth, kHeight);
  const auto cb = MappedCorners(b, kWidth, kHeight);
  double worst = 0;
  for (size_t i = 0; i < ca.size(); ++i) worst = std::max(worst, cv::norm(ca[i] - cb[i]));
  return worst;
}

struct RunStats {
  std::vector<int> tp, num_gt;
  std::vector<bool> registered;
};

// Runs the pipeline over the clip and checks every frame's output on the way.
RunStats RunAndCheck(const PipelineConfig& config, const SimulatedClip& clip, const std::string& what) {
  Pipeline pipeline(config);
  RunStats stats;
  FrameResult result;
  const EvaluationOptions eval;
  for (size_t t = 0; t < clip.frames.size(); ++t) {
    EXPECT_NO_THROW(pipeline.Process(clip.frames[t], &result)) << what << " frame " << t;
    const MotionFrame& motion = result.motion;
    EXPECT_TRUE(IsFinite(motion.H_curr_from_prev)) << what << " frame " << t;
    if (motion.registered && t > 0 && IsFinite(motion.H_curr_from_prev)) {
      EXPECT_LT(MaxCornerError(motion.H_curr_from_prev, clip.H_true[t]), kMaxCornerErrorPx)
          << what << " frame " << t << ": registered with a wrong homography";
    }
    std::vector<Box> boxes;
    for (const Detection& d : result.detections) {
      const Box& b = d.box;
      const bool finite = std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.w) &&
                          std::isfinite(b.h) && std::isfinite(d.score);
      EXPECT_TRUE(finite) << what << " frame " << t;
      EXPECT_TRUE(b.x >= 0 && b.y >= 0 && b.w > 0 && b.h > 0 && b.right() <= kWidth &&
                  b.bottom() <= kHeight)
          << what << " frame " << t << " box " << b.x << "," << b.y << " " << b.w << "x" << b.h;
      boxes.push_back(b);
    }
    const FrameMatch m = MatchFrame(eval, static_cast<int>(t), clip.moving[t], boxes);
    stats.tp.push_back(m.tp());
    stats.num_gt.push_back(m.num_gt);
    stats.registered.push_back(motion.registered);
  }
  return stats;
}

double RecallOver(const RunStats& s, int begin, int end) {
  long long tp = 0, gt = 0;
  for (int t = begin; t < end && t < static_cast<int>(s.tp.size()); ++t) {
    tp += s.tp[t];
    gt += s.num_gt[t];
  }
  return gt > 0 ? static_cast<double>(tp) / gt : 1.0;
}

// Frames after the fault's last frame until the windowed recall is back; -1
// if it never comes back within the clip.
int FramesUntilRecovered(const RunStats& s, const RunStats& reference, int fault_end) {
  for (int t = fault_end; t + kWindow <= static_cast<int>(s.tp.size()); ++t)
    if (RecallOver(s, t, t + kWindow) >= kRecoveredShare * RecallOver(reference, t, t + kWindow))
      return t - fault_end;
  return -1;
}

PipelineConfig Config(StackingMode stacking) {
  PipelineConfig config;
  config.pipeline.method = DetectionMethod::kSegmentation;
  config.pipeline.stacking = stacking;
  config.pipeline.threads = 2;
  return config;
}

// The fault-free run per stacking mode, computed once.
const RunStats& Reference(StackingMode stacking) {
  static const SimulatedClip clip = SimulateFault("none");
  static const RunStats median = RunAndCheck(Config(StackingMode::kMedian), clip, "none median");
  static const RunStats off = RunAndCheck(Config(StackingMode::kOff), clip, "none off");
  return stacking == StackingMode::kMedian ? median : off;
}

class FaultRecovery : public ::testing::TestWithParam<std::string> {};

TEST_P(FaultRecovery, SegmentationRecoversWithAndWithoutStacking) {
  const std::string fault = GetParam();
  const SimulatedClip clip = SimulateFault(fault);
  ASSERT_EQ(static_cast<int>(clip.frames.size()), kFrames);
  const int fault_end = fault == "cut" ? kFaultStart + 1 : kFaultStart + kFaultFrames;
  for (StackingMode stacking : {StackingMode::kMedian, StackingMode::kOff}) {
    const std::string what = fault + " stacking=" + std::string(ToString(stacking));
    const RunStats& reference = Reference(stacking);
    const RunStats s = RunAndCheck(Config(stacking), clip, what);

    // Frames that cannot be related to their predecessor are unregistered.
    if (fault == "black" || fault == "uniform") {
      for (int t = kFaultStart; t < fault_end; ++t)
        EXPECT_FALSE(s.registered[t]) << what << " frame " << t;
    } else if (fault == "cut") {
      EXPECT_FALSE(s.registered[kFaultStart]) << what;
    }
    // Registration works before the fault (otherwise nothing here means much).
    int registered_before = 0;
    for (int t = 1; t < kFaultStart; ++t) registered_before += s.registered[t];
    EXPECT_GE(registered_before, kFaultStart - 3) << what;

    const double pre = RecallOver(s, kWarmup, kFaultStart);
    EXPECT_GT(pre, 0.5) << what << ": the clip is too hard to measure recovery";
    const int back = FramesUntilRecovered(s, reference, fault_end);
    EXPECT_GE(back, 0) << what << ": recall never came back (pre-fault " << pre << ")";
    EXPECT_LE(back, kMaxRecoveryFrames) << what << " (pre-fault recall " << pre << ")";
  }
}

INSTANTIATE_TEST_SUITE_P(AllFaults, FaultRecovery,
                         ::testing::Values("black", "uniform", "cut", "frozen", "dropped", "blur",
                                           "fast_rotation", "zoom"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace aerostack
