#include "aerostack/pipeline/pipeline.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostack/detection/roi_patch.h"
#include "aerostack/pipeline/uncovered_motion.h"
#include "aerostack/pipeline/working_scale.h"
#include "aerostack/stacking/streak_filter.h"
#include "aerostack/util/options.h"

namespace aerostack {

std::string_view ToString(DetectionMethod m) {
  switch (m) {
    case DetectionMethod::kSegmentation: return "segmentation";
    case DetectionMethod::kDetector: return "detector";
    case DetectionMethod::kBaselineDiff: return "baseline-diff";
  }
  return "?";
}

bool FromString(std::string_view s, DetectionMethod* m) {
  return EnumFromString(s, {DetectionMethod::kSegmentation, DetectionMethod::kDetector,
                            DetectionMethod::kBaselineDiff}, m);
}

std::string_view ToString(StackingMode m) {
  switch (m) {
    case StackingMode::kOff: return "off";
    case StackingMode::kAccumulation: return "accumulation";
    case StackingMode::kMean: return "mean";
    case StackingMode::kMedian: return "median";
  }
  return "?";
}

bool FromString(std::string_view s, StackingMode* m) {
  return EnumFromString(s, {StackingMode::kOff, StackingMode::kAccumulation, StackingMode::kMean,
                            StackingMode::kMedian}, m);
}

std::string_view ToString(StackSearch s) { return s == StackSearch::kRoi ? "roi" : "stack"; }

bool FromString(std::string_view s, StackSearch* out) {
  return EnumFromString(s, {StackSearch::kRoi, StackSearch::kStack}, out);
}

void PipelineOptions::DescribeFields(OptionSet* set) {
  set->AddEnum("method", &method, "detection method inside motion ROIs",
               {DetectionMethod::kSegmentation, DetectionMethod::kDetector,
                DetectionMethod::kBaselineDiff});
  set->AddEnum("stacking", &stacking, "image stacking: off or the stack arrangement",
               {StackingMode::kOff, StackingMode::kAccumulation, StackingMode::kMean,
                StackingMode::kMedian});
  set->AddEnum("stack_search", &stack_search,
               "where detection searches a suitable stack: the motion ROI's extent (roi, Sec. 4.5) "
               "or the whole stack area (stack)",
               {StackSearch::kRoi, StackSearch::kStack});
  set->Add("roi_fallback", &roi_fallback,
           "search a motion ROI in the frame when its suitable stacks yield no detection");
  set->Add("uncovered_vectors", &uncovered_vectors,
           "search a stacked cluster's ROI in the frame too when at least this many of its "
           "motion vectors lie outside the stacks' boxes, keeping boxes mostly over those (0 = "
           "off)",
           Range{0, 1000});
  set->Add("uncovered_margin_px", &uncovered_margin_px,
           "a motion vector within this many px of a stack's box counts as covered by it",
           Range{0.0, 1000.0});
  set->Add("stack_master_radius_m", &stack_master_radius_m,
           "a stacked patch keeps only the detection nearest its master, if within this "
           "distance, m (0 = keep all)",
           Range{0.0, 1000.0});
  set->Add("gsd_m_per_px", &gsd_m_per_px, "ground sampling distance of the input (m/px)",
           Range{0.01, 10.0});
  set->Add("fps", &fps, "frame rate of the input (Hz)", Range{1.0, 1000.0});
  set->Add("working_gsd_m_per_px", &working_gsd_m_per_px,
           "input finer than this GSD is resampled to it before detection and the results "
           "mapped back, m/px (0 = never)",
           Range{0.0, 10.0});
  set->Add("threads", &threads, "worker threads; 0 = all cores", Range{0, 256});
  set->Add("overlap_stages", &overlap_stages,
           "compute the next frame's registration and motion while the current frame is "
           "stacked and detected (same results; off when threads = 1)");
}

void PipelineOptions::Check() const { CheckFields(*this); }

namespace {

// Stage options derived from the pipeline-wide GSD, frame rate and stacking
// mode, so the user sets each of them once.
PipelineConfig Resolve(PipelineConfig c) {
  c.pipeline.Check();
  const double gsd = WorkingGsd(c.pipeline);
  c.segmentation.gsd_m_per_px = gsd;
  c.detector.gsd_m_per_px = gsd;
  c.stacking.gsd_m_per_px = gsd;
  // Denser corners near moving objects help the classifier, which rejects
  // the extra candidate blobs they let through, but not the model-free
  // segmentation, which keeps them (README: motion detection).
  if (c.registration.dense_min_distance_px < 0 &&
      c.pipeline.method == DetectionMethod::kSegmentation) {
    c.registration.dense_min_distance_px = 0;
  }
  // Streak removal flattens what stacking leaves of the background, so the
  // segmentation's quantile threshold takes the vehicle; the classifier,
  // trained on unfiltered images, gains on some presets and loses on others
  // (README: image stacking).
  if (c.stacking.streak_radius_m < 0) {
    c.stacking.streak_radius_m =
        c.pipeline.method == DetectionMethod::kSegmentation ? kSegmentationStreakRadiusM : 0;
  }
  switch (c.pipeline.stacking) {
    case StackingMode::kAccumulation: c.stacking.arrangement = StackArrangement::kAccumulation; break;
    case StackingMode::kMean: c.stacking.arrangement = StackArrangement::kCircularMean; break;
    case StackingMode::kMedian: c.stacking.arrangement = StackArrangement::kCircularMedian; break;
    case StackingMode::kOff: break;
  }
  return c;
}

// The part of a stacked patch that detection searches. Sec. 4.5: a suitable
// stack replaces the image of the motion ROI, so with stack_search = roi it
// is the axis-aligned hull of `roi` in patch coordinates (criterion 2 keeps
// it inside; not the whole stack area: the segmentation quantile assumes the
// object fills ~q of the searched pixels); with stack_search = stack, the
// whole stack.
cv::Rect SearchRegion(const OrientedBox& roi, StackSearch search, const SearchPatch& patch) {
  const cv::Rect whole(0, 0, patch.image.cols, patch.image.rows);
  if (search == StackSearch::kStack) return whole;
  const Affine2 patch_from_image = Invert(patch.image_from_patch);
  std::vector<cv::Point2d> corners;
  for (const cv::Point2d& c : roi.Corners()) corners.push_back(Apply(patch_from_image, c));
  const Box hull =
      Intersect(BoundingBox(corners), Box{0, 0, double(whole.width), double(whole.height)});
  const int x0 = static_cast<int>(std::floor(hull.x)), y0 = static_cast<int>(std::floor(hull.y));
  const int x1 = static_cast<int>(std::ceil(hull.right())),
            y1 = static_cast<int>(std::ceil(hull.bottom()));
  if (x1 - x0 < 2 || y1 - y0 < 2) return whole;
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

// Crops a stacked patch to `region` and shifts image_from_patch; with
// radius_px > 0 the crop is streak-removed (stacking.streak_radius_m), its
// windows reaching into the whole stack's columns.
void CropStack(const cv::Rect& region, int radius_px, SearchPatch* patch) {
  if (radius_px > 0) {
    cv::Mat flat;
    RemoveStreaks(patch->image, patch->valid, radius_px, region, &flat);
    patch->image = std::move(flat);
  } else {
    patch->image = patch->image(region);
  }
  if (!patch->valid.empty()) patch->valid = patch->valid(region);
  const cv::Point2d t = Apply(patch->image_from_patch, cv::Point2d(region.x, region.y));
  patch->image_from_patch(0, 2) = t.x;
  patch->image_from_patch(1, 2) = t.y;
}

}  // namespace

std::vector<std::unique_ptr<OptionSet>> BindOptionSets(PipelineConfig* config) {
  std::vector<std::unique_ptr<OptionSet>> sets;
  sets.push_back(BindOptions(&config->pipeline));
  sets.push_back(BindOptions(&config->registration));
  sets.push_back(BindOptions(&config->motion));
  sets.push_back(BindOptions(&config->segmentation));
  sets.push_back(BindOptions(&config->detector));
  sets.push_back(BindOptions(&config->postprocess));
  sets.push_back(BindOptions(&config->stacking));
  sets.push_back(BindOptions(&config->baseline_diff));
  sets.push_back(BindOptions(&config->tracking));
  return sets;
}

void PipelineConfig::Check() const {
  const PipelineConfig c = Resolve(*this);
  c.registration.Check();
  c.motion.Check();
  c.segmentation.Check();
  c.detector.Check();
  c.postprocess.Check();
  c.stacking.Check();
  c.baseline_diff.Check();
  c.tracking.Check();
}

Pipeline::Pipeline(const PipelineConfig& config) : config_(Resolve(config)) {
  config_.Check();
  const PipelineOptions& p = config_.pipeline;
  // OpenCV's pool is process-wide; the last pipeline constructed sets it.
  cv::setNumThreads(p.threads > 0 ? p.threads : cv::getNumberOfCPUs());
  switch (p.method) {
    case DetectionMethod::kSegmentation:
      detector_ = std::make_unique<Segmenter>(config_.segmentation);
      break;
    case DetectionMethod::kDetector:
      detector_ = std::make_unique<VehicleDetector>(config_.detector);
      break;
    case DetectionMethod::kBaselineDiff:
      break;
  }
  StartStatefulStages();
}

void Pipeline::StartStatefulStages() {
  const PipelineOptions& p = config_.pipeline;
  motion_ = std::make_unique<MotionDetector>(config_.registration, config_.motion,
                                             WorkingGsd(p), p.fps);
  if (p.method == DetectionMethod::kBaselineDiff) {
    baseline_ = std::make_unique<BaselineDiffDetector>(config_.baseline_diff, WorkingGsd(p));
  }
  if (p.stacking != StackingMode::kOff && detector_) {
    stacks_ = std::make_unique<StackManager>(config_.stacking);
  }
}

Pipeline::~Pipeline() = default;

void Pipeline::Reset() {
  // The stateful stages start anew, so that a reset pipeline gives exactly
  // what a new one gives (the motion stage's own Reset() leaves state that
  // changes the next frames' boxes slightly; python/tests/pipeline_test).
  StartStatefulStages();
  frame_index_ = 0;
}

void Pipeline::DetectInPatches(const std::vector<const SearchPatch*>& patches,
                               std::vector<Detection>* out) {
  boxes_.resize(patches.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(patches.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      boxes_[i].clear();
      detector_->Detect(*patches[i], &boxes_[i]);
    }
  });
  const double radius_px = config_.pipeline.stack_master_radius_m / WorkingGsd(config_.pipeline);
  detection_begin_.clear();
  for (size_t i = 0; i < patches.size(); ++i) {
    if (radius_px > 0) KeepBoxNearestMaster(*patches[i], radius_px, &boxes_[i]);
    detection_begin_.push_back(out->size());
    ToImageDetections(*patches[i], boxes_[i], detector_->method_name(), out);
  }
  detection_begin_.push_back(out->size());
}

void Pipeline::CollectStackResults(const FrameResult& result) {
  const size_t n_clusters = result.motion.clusters.size();
  cluster_stacked_.assign(n_clusters, 0);
  stack_boxes_.resize(std::max(stack_boxes_.size(), n_clusters));
  for (size_t c = 0; c < n_clusters; ++c) stack_boxes_[c].clear();
  for (size_t i = 0; i < patches_.size(); ++i) {
    const int c = patches_[i]->cluster;
    if (patches_[i]->source != "stack" || c < 0 || static_cast<size_t>(c) >= n_clusters) continue;
    cluster_stacked_[c] = 1;
    for (size_t d = detection_begin_[i]; d < detection_begin_[i + 1]; ++d) {
      stack_boxes_[c].push_back(result.detections[d].box);
    }
  }
}

void Pipeline::SearchUncoveredMotion(const cv::Mat& gray, FrameResult* result) {
  const PipelineOptions& p = config_.pipeline;
  const MotionFrame& motion = result->motion;
  auto member_positions = [&](size_t c) -> const std::vector<cv::Point2d>& {
    members_.clear();
    for (int i : motion.clusters[c].members) members_.push_back(motion.vectors[i].position);
    return members_;
  };
  uncovered_patches_.clear();
  for (size_t c = 0; c < motion.clusters.size(); ++c) {
    if (stack_boxes_[c].empty() ||
        CountUncovered(member_positions(c), stack_boxes_[c], p.uncovered_margin_px) <
            p.uncovered_vectors) {
      continue;
    }
    ExtractRoiPatch(gray, motion.clusters[c], static_cast<int>(c), &roi_patches_[c]);
    uncovered_patches_.push_back(&roi_patches_[c]);
  }
  if (uncovered_patches_.empty()) return;
  uncovered_detections_.clear();
  DetectInPatches(uncovered_patches_, &uncovered_detections_);
  for (size_t i = 0; i < uncovered_patches_.size(); ++i) {
    const size_t c = static_cast<size_t>(uncovered_patches_[i]->cluster);
    member_positions(c);
    for (size_t d = detection_begin_[i]; d < detection_begin_[i + 1]; ++d) {
      if (KeepUncoveredBox(uncovered_detections_[d].box, members_, stack_boxes_[c],
                           p.uncovered_margin_px, p.uncovered_vectors)) {
        result->detections.push_back(std::move(uncovered_detections_[d]));
      }
    }
  }
  patches_.insert(patches_.end(), uncovered_patches_.begin(), uncovered_patches_.end());
}

StageTimes Pipeline::stage_times() const {
  StageTimes all = motion_times_;
  all.Merge(times_);
  return all;
}

void Pipeline::Process(const cv::Mat& gray, FrameResult* result, double time_s) {
  ProcessMotion(gray, result, time_s);
  ProcessDetection(gray, result);
}

void Pipeline::ProcessMotion(const cv::Mat& gray, FrameResult* result, double time_s) {
  AEROSTACK_CHECK(gray.type() == CV_8UC1);
  result->frame = frame_index_++;
  result->time_s = time_s >= 0 ? time_s : result->frame / config_.pipeline.fps;
  result->image_size = gray.size();
  const double scale = WorkingScale(config_.pipeline);
  Stopwatch watch;
  if (scale >= 1) {
    result->working_frame = gray;
  } else {
    const cv::Size size(std::max(1, static_cast<int>(std::lround(gray.cols * scale))),
                        std::max(1, static_cast<int>(std::lround(gray.rows * scale))));
    cv::resize(gray, result->working_frame, size, 0, 0, cv::INTER_AREA);
    motion_times_.Add("resample", watch.ElapsedMs());
    watch.Restart();
  }
  motion_->Process(result->working_frame, &result->motion);
  motion_times_.Add("motion", watch.ElapsedMs());
}

void Pipeline::ProcessDetection(const cv::Mat& input, FrameResult* result) {
  AEROSTACK_CHECK(input.type() == CV_8UC1);
  const cv::Mat& gray = result->working_frame;
  ProcessAtWorkingScale(gray, result);
  if (gray.size() != input.size()) {
    MapToInput(double(input.cols) / gray.cols, double(input.rows) / gray.rows, result);
  }
}

void Pipeline::ProcessAtWorkingScale(const cv::Mat& gray, FrameResult* result) {
  result->detections.clear();
  result->patches.clear();
  result->stacked_patches = 0;
  const MotionFrame& motion = result->motion;
  Stopwatch watch;

  if (baseline_) {
    watch.Restart();
    baseline_->Process(gray, motion.H_curr_from_prev, motion.registered, &result->detections);
    times_.Add("baseline-diff", watch.ElapsedMs());
    return;
  }

  if (stacks_) {
    watch.Restart();
    if (!motion.registered) stacks_->Reset();
    stacks_->Update(gray, motion);
    times_.Add("stack update", watch.ElapsedMs());
  }

  watch.Restart();
  const int n_clusters = static_cast<int>(motion.clusters.size());
  if (static_cast<int>(roi_patches_.size()) < n_clusters) roi_patches_.resize(n_clusters);
  stack_patches_.clear();
  patches_.clear();
  for (int c = 0; c < n_clusters; ++c) {
    cluster_stacks_.clear();
    if (stacks_) stacks_->SuitablePatches(motion, c, &cluster_stacks_);
    for (auto& sp : cluster_stacks_) {
      CropStack(SearchRegion(motion.clusters[c].roi, config_.pipeline.stack_search, sp),
                config_.stacking.StreakRadiusPx(), &sp);
      stack_patches_.push_back(std::move(sp));
    }
    if (cluster_stacks_.empty()) {
      ExtractRoiPatch(gray, motion.clusters[c], c, &roi_patches_[c]);
      patches_.push_back(&roi_patches_[c]);
    }
  }
  result->stacked_patches = static_cast<int>(stack_patches_.size());
  for (const auto& sp : stack_patches_) patches_.push_back(&sp);
  times_.Add("patches", watch.ElapsedMs());

  watch.Restart();
  DetectInPatches(patches_, &result->detections);
  if (!stack_patches_.empty()) CollectStackResults(*result);
  if (config_.pipeline.roi_fallback && !stack_patches_.empty()) {
    // Clusters served by stacks only (a stacked cluster has no ROI patch),
    // none of which found anything.
    fallback_.clear();
    for (int c = 0; c < n_clusters; ++c) {
      if (!cluster_stacked_[c] || !stack_boxes_[c].empty()) continue;
      ExtractRoiPatch(gray, motion.clusters[c], c, &roi_patches_[c]);
      fallback_.push_back(&roi_patches_[c]);
    }
    if (!fallback_.empty()) {
      DetectInPatches(fallback_, &result->detections);
      patches_.insert(patches_.end(), fallback_.begin(), fallback_.end());
    }
  }
  if (config_.pipeline.uncovered_vectors > 0 && !stack_patches_.empty()) {
    SearchUncoveredMotion(gray, result);
  }
  times_.Add("detection", watch.ElapsedMs());

  watch.Restart();
  positions_.clear();
  for (const auto& v : motion.vectors) positions_.push_back(v.position);
  Postprocess(config_.postprocess, detector_->method_name(), positions_, &result->detections);
  KeepInView(config_.postprocess, Box{0, 0, double(gray.cols), double(gray.rows)},
             &result->detections);
  times_.Add("postprocess", watch.ElapsedMs());

  if (stacks_) {
    watch.Restart();
    stacks_->InitializeFromDetections(result->detections, motion);
    times_.Add("stack init", watch.ElapsedMs());
  }

  for (const SearchPatch* p : patches_) {
    result->patches.push_back(
        {p->image_from_patch, p->image.size(), p->source, p->stack_id, p->cluster});
  }
}

}  // namespace aerostack
