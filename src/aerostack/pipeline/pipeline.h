// The moving object detection pipeline of the paper (Fig. 2), frame by frame:
//
//   frame -> independent motion detection (registration + motion vectors +
//            single-linkage clusters + motion ROIs)            [Sec. 3.2]
//         -> image stacking: master vectors, k-NN association, pose update,
//            stack update                                      [Sec. 4.2-4.4]
//         -> per motion cluster: suitable stacks replace the motion ROI,
//            otherwise the ROI rotated upright                  [Sec. 4.5]
//         -> detection or segmentation in every patch (in parallel)
//         -> the ROIs of stacked clusters whose stacks found nothing, or left
//            motion vectors outside their boxes, searched too  [GUESS]
//         -> duplicate fusion / NMS and outlier removal         [Sec. 3.3]
//         -> detections; they initialise new stacks for the next frame.
//
// `method = baseline-diff` replaces everything after registration by the
// OpenCV-style frame-differencing baseline (pipeline/baseline_diff.h).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aerostack/detection/object_detector.h"
#include "aerostack/detection/postprocess.h"
#include "aerostack/detection/segmentation.h"
#include "aerostack/detection/vehicle_detector.h"
#include "aerostack/io/detections.h"
#include "aerostack/motion/motion_detector.h"
#include "aerostack/pipeline/baseline_diff.h"
#include "aerostack/stacking/stack_manager.h"
#include "aerostack/tracking/tracker.h"
#include "aerostack/util/timer.h"

namespace aerostack {

class OptionSet;

enum class DetectionMethod { kSegmentation, kDetector, kBaselineDiff };
std::string_view ToString(DetectionMethod m);
bool FromString(std::string_view s, DetectionMethod* m);

// "off" or one of the stack arrangements of Sec. 4.4.
enum class StackingMode { kOff, kAccumulation, kMean, kMedian };
std::string_view ToString(StackingMode m);
bool FromString(std::string_view s, StackingMode* m);

// Where detection searches a suitable stack (see PipelineOptions).
enum class StackSearch { kRoi, kStack };
std::string_view ToString(StackSearch s);
bool FromString(std::string_view s, StackSearch* out);

struct PipelineOptions {
  static constexpr const char* kSection = "pipeline";
  DetectionMethod method = DetectionMethod::kSegmentation;
  // The paper's choice: circular buffer with pixelwise median (Sec. 5.1).
  StackingMode stacking = StackingMode::kMedian;
  // Sec. 4.5 replaces "the original image of the motion cluster" by the
  // stacked image: detection searches the motion ROI's extent inside the
  // stack (roi). `stack` searches the whole stack area instead.
  StackSearch stack_search = StackSearch::kRoi;
  // When the suitable stacks of a motion cluster yield no detection, search
  // its motion ROI in the current frame after all [GUESS, not in the paper,
  // which uses the stack instead of the ROI]. On by default: the detector,
  // whose scores are lower on the smoother stacked images, misses vehicles
  // there (figures in docs/measurements.md).
  bool roi_fallback = true;
  // Motion the stacks leave unexplained (uncovered_motion.h) [GUESS, not in
  // the paper]: when at least this many of a stacked cluster's motion
  // vectors lie outside every box its stacks gave, its ROI is searched in
  // the current frame too, for the vehicle without a master. 0 = off. 3: a
  // few vectors suffice for a vehicle's corners (docs/measurements.md).
  int uncovered_vectors = 3;
  // A vector within this margin of a stack's box is covered by it, px
  // [GUESS; 0: larger margins did not help, docs/measurements.md].
  double uncovered_margin_px = 0;
  // A stack is sharp for one object, its master's: with a radius > 0,
  // detection in a stacked patch keeps only the box nearest the master
  // (within stack_master_radius_m). 0 keeps every box (the paper does not
  // say). It matters with stack_search = stack, where the whole stack area
  // holds smeared neighbours; with the default roi search it hardly changes
  // the f-score (docs/measurements.md).
  double stack_master_radius_m = 0.0;
  // Ground sampling distance and frame rate of the input; every option given
  // in metres or km/h is converted with these.
  double gsd_m_per_px = 0.3;
  double fps = 25.0;
  // Input finer than this is resampled to it before any stage runs, and the
  // results are mapped back (working_scale.h), m/px; 0 = never resample.
  // 0.2 m/px: cars ~22 px long, near the size the stages are designed for
  // (the paper's footage and the detector model are 0.3 m/px) with more
  // corners per car and a finer registration than 0.25 (UAVDT, detector with
  // median stacking: f 0.833 against 0.788 on M0703, 0.771 against 0.756 on
  // M1303; 0.15 gave 0.830 and 0.772 for 1.8 times the pixels;
  // docs/measurements.md) [GUESS, measured].
  double working_gsd_m_per_px = 0.2;
  // Worker threads for per-patch detection and OpenCV; 0 = all cores.
  int threads = 0;
  // The runner computes frame t+1's registration and motion vectors while
  // frame t is stacked and detected (pipeline/stage_overlap.h); the results
  // are those of frame-by-frame Process(). Off when threads = 1, which then
  // means one thread. On by default: the motion stage is the longest, and
  // its serial parts (homography fit, corner selection) leave a core idle.
  bool overlap_stages = true;
  void DescribeFields(OptionSet* set);
  void Check() const;
};

// stacking.streak_radius_m for the segmentation when left to the pipeline,
// m [GUESS]: longer than a 12 m bus (docs/measurements.md).
inline constexpr double kSegmentationStreakRadiusM = 12.0;

// Every option of the pipeline's stages.
struct PipelineConfig {
  PipelineOptions pipeline;
  RegistrationOptions registration;
  MotionOptions motion;
  SegmentationOptions segmentation;
  DetectorOptions detector;
  PostprocessOptions postprocess;
  StackingOptions stacking;
  BaselineDiffOptions baseline_diff;
  TrackingOptions tracking;  // run by the runner (runner.h) on each frame's detections
  void Check() const;
};

// Option sets bound to every stage's options of *config, in config-file
// order (valid while *config lives): for config files and --set.
std::vector<std::unique_ptr<OptionSet>> BindOptionSets(PipelineConfig* config);

// Where detection ran in a frame (for drawing and statistics).
struct PatchInfo {
  Affine2 image_from_patch;
  cv::Size size;
  std::string source;  // "roi" or "stack"
  int stack_id = -1;
  int cluster = -1;
};

struct FrameResult {
  int frame = 0;
  // Seconds since the first frame: the frame's timestamp when the caller
  // gives one (Process), else frame / pipeline.fps.
  double time_s = 0;
  cv::Size image_size;  // the input frame's, px (detections' coordinates)
  MotionFrame motion;
  std::vector<Detection> detections;   // final, image coordinates
  std::vector<PatchInfo> patches;      // what detection ran on
  int stacked_patches = 0;             // patches that came from stacks
  // The frame the stages saw (the input, or its copy resampled to the
  // working scale, working_scale.h): what the stacks' coordinates refer to.
  cv::Mat working_frame;
};

class Pipeline {
 public:
  // Throws aerostack::Error for invalid options or an unreadable model.
  explicit Pipeline(const PipelineConfig& config);
  ~Pipeline();
  // Processes the next frame (CV_8UC1, constant size). `time_s` is its
  // timestamp in seconds since the first frame; < 0 = frame / pipeline.fps.
  void Process(const cv::Mat& gray, FrameResult* result, double time_s = -1);
  // Process() in its two halves, called in this order for each frame with
  // the same *result: ProcessMotion (registration, motion vectors, clusters;
  // fills frame, time_s and motion) and ProcessDetection (stacking,
  // detection, postprocessing). They share no state, so ProcessMotion of
  // frame t+1 may run on another thread while ProcessDetection of frame t
  // runs (stage_overlap.h); each half on its own stays in frame order.
  void ProcessMotion(const cv::Mat& gray, FrameResult* result, double time_s = -1);
  void ProcessDetection(const cv::Mat& gray, FrameResult* result);
  void Reset();

  // Accumulated ms per stage (both halves).
  StageTimes stage_times() const;
  const StackManager* stacks() const { return stacks_.get(); }
  StackManager* mutable_stacks() { return stacks_.get(); }  // nullptr when stacking is off
  const PipelineConfig& config() const { return config_; }
  // What the last ProcessDetection() ran detection on (ROI and stack
  // patches, working px); valid until the next call.
  const std::vector<const SearchPatch*>& detection_patches() const { return patches_; }

 private:
  // Creates the stages that hold state across frames (motion, stacks,
  // baseline) from config_; the constructor and Reset() share it.
  void StartStatefulStages();
  // ProcessDetection() at the working scale: every coordinate in *result is
  // of `gray` (result->working_frame).
  void ProcessAtWorkingScale(const cv::Mat& gray, FrameResult* result);
  // Appends the detections of `patches` to *out; detection_begin_[i] is
  // where patch i's start (one entry more than patches: the end).
  void DetectInPatches(const std::vector<const SearchPatch*>& patches, std::vector<Detection>* out);
  // After the first DetectInPatches() pass: per cluster, whether a stack
  // served it and the boxes its stacks gave (cluster_stacked_,
  // stack_boxes_), for roi_fallback and uncovered_vectors.
  void CollectStackResults(const FrameResult& result);
  // PipelineOptions::uncovered_vectors: searches the ROIs with unexplained
  // motion.
  void SearchUncoveredMotion(const cv::Mat& gray, FrameResult* result);

  PipelineConfig config_;
  std::unique_ptr<MotionDetector> motion_;
  std::unique_ptr<StackManager> stacks_;
  std::unique_ptr<ObjectDetector> detector_;
  std::unique_ptr<BaselineDiffDetector> baseline_;
  StageTimes times_;         // ProcessDetection's stages
  StageTimes motion_times_;  // ProcessMotion's (kept apart: the halves may run concurrently)
  int frame_index_ = 0;
  // Per-frame buffers, kept alive across frames.
  std::vector<SearchPatch> roi_patches_;      // one per motion cluster, reused
  std::vector<SearchPatch> stack_patches_;    // suitable stacks of this frame
  std::vector<SearchPatch> cluster_stacks_;   // suitable stacks of one cluster
  std::vector<const SearchPatch*> patches_;   // what detection runs on
  std::vector<uint8_t> cluster_stacked_;      // per cluster: searched in a stack
  std::vector<const SearchPatch*> fallback_;  // ROIs of stacked clusters with no box
  std::vector<size_t> detection_begin_;       // see DetectInPatches()
  std::vector<std::vector<Box>> stack_boxes_;  // per cluster: boxes its stacks gave
  std::vector<const SearchPatch*> uncovered_patches_;  // ROIs with unexplained motion
  std::vector<Detection> uncovered_detections_;
  std::vector<cv::Point2d> members_;           // one cluster's vector positions
  std::vector<std::vector<ScoredBox>> boxes_;
  std::vector<cv::Point2d> positions_;
};

}  // namespace aerostack
