#include "aerostack/pipeline/gsd_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

#include <fmt/core.h>

#include "aerostack/detection/vehicle_detector.h"
#include "aerostack/pipeline/working_scale.h"
#include "aerostack/util/options.h"

namespace aerostack {

void GsdEstimateOptions::DescribeFields(OptionSet* set) {
  set->Add("frames", &frames, "frames at the start of the footage the estimate uses",
           Range{10, 100000});
  set->Add("min_frames", &min_frames, "footage shorter than this gets no estimate",
           Range{2, 100000});
  set->Add("min_gsd_m_per_px", &min_gsd_m_per_px, "finest GSD hypothesis, m/px",
           Range{0.005, 10.0});
  set->Add("max_gsd_m_per_px", &max_gsd_m_per_px, "coarsest GSD hypothesis, m/px",
           Range{0.005, 10.0});
  set->Add("ratio", &ratio, "ratio of neighbouring hypotheses", Range{1.1, 10.0});
  set->Add("fine_steps", &fine_steps,
           "fine hypotheses per coarse step on each side of the best coarse one", Range{1, 64});
  set->Add("min_detections", &min_detections,
           "positive detections a hypothesis needs before it counts", Range{1, 100000});
}

void GsdEstimateOptions::Check() const {
  CheckFields(*this);
  CheckOption(max_gsd_m_per_px >= min_gsd_m_per_px, kSection, "max_gsd_m_per_px",
              max_gsd_m_per_px, ">= gsd_estimate.min_gsd_m_per_px");
}

namespace {

// The best positive score among `boxes` (0 without one); adds the positive
// ones to *positives.
template <typename Boxes>
double BestPositiveScore(const Boxes& boxes, int* positives) {
  double best = 0;
  for (const auto& b : boxes) {
    if (b.score <= 0) continue;
    ++*positives;
    best = std::max(best, static_cast<double>(b.score));
  }
  return best;
}

// The pipeline that probes hypothesis `gsd`: the detector at its base scale,
// stacking off.
PipelineConfig ProbeConfig(const PipelineConfig& base, double gsd) {
  PipelineConfig config = base;
  config.pipeline.method = DetectionMethod::kDetector;
  config.pipeline.stacking = StackingMode::kOff;
  config.pipeline.gsd_m_per_px = gsd;
  config.detector.scales = "1";
  return config;
}

// One detector run at `gsd`: positive detections and the mean best score.
GsdHypothesisResult Measure(const PipelineConfig& base, const std::vector<cv::Mat>& frames,
                            double gsd) {
  const PipelineConfig config = ProbeConfig(base, gsd);
  Pipeline pipeline(config);
  GsdHypothesisResult r;
  r.hypothesis_m_per_px = gsd;
  FrameResult result;
  double best_sum = 0;
  for (const cv::Mat& frame : frames) {
    pipeline.Process(frame, &result);
    best_sum += BestPositiveScore(result.detections, &r.detections);
  }
  if (!frames.empty()) r.evidence = best_sum / static_cast<double>(frames.size());
  return r;
}

// The pipeline at `gsd` once more; on each frame's detection patches the
// detector scores at hypotheses gsd * ratio^(j / steps), j = -steps..steps
// (the first and last are one coarse step away). The evidence of a fine
// hypothesis is the mean over patches of the patch's best positive score:
// with the patches fixed, every moving object counts, not only the frame's
// most car-like one (on the simulator this halves the worst error at
// 0.5 m/px, docs/measurements.md). A patch is in working px
// of WorkingGsd(gsd) m/px under the hypothesis `gsd`, so under g it is in
// px of WorkingGsd(gsd) * g / gsd m/px.
std::vector<GsdHypothesisResult> MeasureFine(const PipelineConfig& base,
                                             const std::vector<cv::Mat>& frames, double gsd,
                                             double ratio, int steps) {
  const PipelineConfig config = ProbeConfig(base, gsd);
  Pipeline pipeline(config);
  std::vector<GsdHypothesisResult> fine(2 * steps + 1);
  std::vector<std::unique_ptr<VehicleDetector>> detectors;
  const DetectorModel model = LoadDetectorModel(
      config.detector.model_path.empty() ? DefaultDetectorModelPath() : config.detector.model_path);
  for (int j = -steps; j <= steps; ++j) {
    const double g = gsd * std::pow(ratio, static_cast<double>(j) / steps);
    fine[j + steps].hypothesis_m_per_px = g;
    DetectorOptions o = config.detector;
    o.gsd_m_per_px = WorkingGsd(config.pipeline) * g / gsd;
    detectors.push_back(std::make_unique<VehicleDetector>(o, model));
  }
  FrameResult result;
  std::vector<ScoredBox> boxes;
  size_t patches = 0;
  for (const cv::Mat& frame : frames) {
    pipeline.Process(frame, &result);
    patches += pipeline.detection_patches().size();
    for (const SearchPatch* patch : pipeline.detection_patches()) {
      for (size_t k = 0; k < detectors.size(); ++k) {
        boxes.clear();
        detectors[k]->Detect(*patch, &boxes);
        fine[k].evidence += BestPositiveScore(boxes, &fine[k].detections);
      }
    }
  }
  for (GsdHypothesisResult& r : fine) {
    if (patches > 0) r.evidence /= static_cast<double>(patches);
  }
  return fine;
}

}  // namespace

GsdEstimate EstimateGsd(const GsdEstimateOptions& options, const PipelineConfig& base,
                        const std::vector<cv::Mat>& frames) {
  options.Check();
  GsdEstimate out;
  const std::vector<cv::Mat> used(frames.begin(),
                                  frames.begin() + std::min<size_t>(frames.size(), options.frames));
  if (static_cast<int>(used.size()) < options.min_frames) {
    out.message = fmt::format("GSD estimate: the footage has {} frames, too few for an estimate "
                              "(need {})",
                              used.size(), options.min_frames);
    return out;
  }
  for (double g = options.min_gsd_m_per_px; g <= options.max_gsd_m_per_px * 1.0001;
       g *= options.ratio) {
    out.ladder.push_back(Measure(base, used, g));
  }
  int best = -1;
  for (int k = 0; k < static_cast<int>(out.ladder.size()); ++k) {
    if (out.ladder[k].detections < options.min_detections) continue;
    if (best < 0 || out.ladder[k].evidence > out.ladder[best].evidence) best = k;
  }
  if (best < 0) {
    out.message = fmt::format(
        "GSD estimate: too few moving vehicles in the first {} frames (need {} detections at one "
        "hypothesis)",
        used.size(), options.min_detections);
    return out;
  }
  // Fine ladders on the ROIs of the best coarse hypothesis and of the best
  // one not next to it: each pipeline runs once more, and the detector
  // rescans the same patches at the fine hypotheses, so that only the scale
  // changes between them, not the ROIs. The candidate whose fine peak scores
  // its ROIs higher wins: a chance peak of the coarse ladder (texture or
  // vehicle parts scored at a wrong scale) scores its own ROIs poorly.
  int second = -1;
  for (int k = 0; k < static_cast<int>(out.ladder.size()); ++k) {
    if (std::abs(k - best) < 2 || out.ladder[k].detections < options.min_detections) continue;
    if (second < 0 || out.ladder[k].evidence > out.ladder[second].evidence) second = k;
  }
  const int steps = options.fine_steps;
  std::vector<GsdHypothesisResult> fine;
  int peak = steps, chosen = best;
  for (int candidate : {best, second}) {
    if (candidate < 0) continue;
    std::vector<GsdHypothesisResult> f = MeasureFine(
        base, used, out.ladder[candidate].hypothesis_m_per_px, options.ratio, steps);
    int p = steps;
    for (int j = 1; j + 1 < static_cast<int>(f.size()); ++j) {
      if (f[j].evidence > f[p].evidence) p = j;
    }
    if (fine.empty() || f[p].evidence > fine[peak].evidence) {
      fine = std::move(f);
      peak = p;
      chosen = candidate;
    }
  }
  const GsdHypothesisResult& coarse = out.ladder[chosen];
  // Parabola through the evidence at the peak and its fine neighbours, on
  // log(g): the vertex refines the estimate by at most half a fine step.
  const double step = std::log(options.ratio) / steps;
  double log_g = std::log(fine[peak].hypothesis_m_per_px);
  const double y0 = fine[peak - 1].evidence, y1 = fine[peak].evidence,
               y2 = fine[peak + 1].evidence;
  const double curvature = y0 - 2 * y1 + y2;
  if (curvature < 0) log_g += 0.5 * step * (y0 - y2) / curvature;
  out.fine = fine;
  out.success = true;
  out.gsd_m_per_px = std::exp(log_g);
  out.detections = coarse.detections;
  out.evidence = fine[peak].evidence;
  out.message = fmt::format(
      "GSD estimate: {:.3f} m/px (the detector's scores peak there: best score {:.1f} per motion "
      "ROI, {} detections in the first {} frames)",
      out.gsd_m_per_px, out.evidence, out.detections, used.size());
  return out;
}

}  // namespace aerostack
