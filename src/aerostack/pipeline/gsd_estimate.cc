#include "aerostack/pipeline/gsd_estimate.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "aerostack/util/options.h"

namespace aerostack {

void GsdEstimateOptions::DescribeFields(OptionSet* set) {
  set->Add("frames", &frames, "frames at the start of the footage the estimate uses",
           Range{10, 100000});
  set->Add("min_gsd_m_per_px", &min_gsd_m_per_px, "finest GSD hypothesis, m/px",
           Range{0.005, 10.0});
  set->Add("max_gsd_m_per_px", &max_gsd_m_per_px, "coarsest GSD hypothesis, m/px",
           Range{0.005, 10.0});
  set->Add("ratio", &ratio, "ratio of neighbouring hypotheses", Range{1.1, 10.0});
  set->Add("min_boxes", &min_boxes, "boxes a hypothesis needs before it counts",
           Range{1, 100000});
  set->Add("border_px", &border_px, "boxes this close to the border are not measured, px",
           Range{0.0, 1000.0});
  set->Add("max_box_fraction", &max_box_fraction,
           "hypotheses whose median box is longer than this fraction of the frame's short side "
           "are not used",
           Range{0.01, 1.0});
}

void GsdEstimateOptions::Check() const {
  CheckFields(*this);
  CheckOption(max_gsd_m_per_px >= min_gsd_m_per_px, kSection, "max_gsd_m_per_px",
              max_gsd_m_per_px, ">= gsd_estimate.min_gsd_m_per_px");
}

namespace {

// One segmentation run at `gsd`: the median long side of the boxes clear of
// the border.
GsdHypothesisResult Measure(const GsdEstimateOptions& options, const PipelineConfig& base,
                            const std::vector<cv::Mat>& frames, double gsd) {
  PipelineConfig config = base;
  config.pipeline.method = DetectionMethod::kSegmentation;
  config.pipeline.stacking = StackingMode::kOff;
  config.pipeline.gsd_m_per_px = gsd;
  Pipeline pipeline(config);
  std::vector<double> lengths;
  FrameResult result;
  const double b = options.border_px;
  for (const cv::Mat& frame : frames) {
    pipeline.Process(frame, &result);
    for (const Detection& d : result.detections) {
      if (d.box.x < b || d.box.y < b || d.box.right() > frame.cols - b ||
          d.box.bottom() > frame.rows - b) {
        continue;
      }
      lengths.push_back(std::max(d.box.w, d.box.h));
    }
  }
  GsdHypothesisResult r;
  r.hypothesis_m_per_px = gsd;
  r.boxes = static_cast<int>(lengths.size());
  if (lengths.empty()) return r;
  auto mid = lengths.begin() + lengths.size() / 2;
  std::nth_element(lengths.begin(), mid, lengths.end());
  r.median_length_px = *mid;
  return r;
}

}  // namespace

GsdEstimate EstimateGsd(const GsdEstimateOptions& options, const PipelineConfig& base,
                        const std::vector<cv::Mat>& frames) {
  options.Check();
  GsdEstimate out;
  const std::vector<cv::Mat> used(frames.begin(),
                                  frames.begin() + std::min<size_t>(frames.size(), options.frames));
  for (double g = options.min_gsd_m_per_px; g <= options.max_gsd_m_per_px * 1.0001;
       g *= options.ratio) {
    out.ladder.push_back(Measure(options, base, used, g));
  }
  // Box length in metres at each hypothesis; the smallest is the best fit.
  const int n = static_cast<int>(out.ladder.size());
  int best = -1;
  const double max_length_px = options.max_box_fraction * std::min(used.empty() ? 0 : used[0].cols,
                                                                    used.empty() ? 0 : used[0].rows);
  auto metres = [&](int k) {
    return out.ladder[k].hypothesis_m_per_px * out.ladder[k].median_length_px;
  };
  auto usable = [&](int k) {
    return out.ladder[k].boxes >= options.min_boxes &&
           out.ladder[k].median_length_px <= max_length_px;
  };
  for (int k = 0; k < n; ++k) {
    if (usable(k) && (best < 0 || metres(k) < metres(best))) best = k;
  }
  if (best < 0) {
    out.message = fmt::format(
        "GSD estimate: too few moving vehicles in the first {} frames (need {} boxes at one "
        "hypothesis)",
        used.size(), options.min_boxes);
    return out;
  }
  // Parabola through log(metres) at the best hypothesis and its neighbours,
  // on log(g): the vertex refines the estimate between ladder steps.
  double log_g = std::log(out.ladder[best].hypothesis_m_per_px);
  if (best > 0 && best + 1 < n && usable(best - 1) && usable(best + 1)) {
    const double y0 = std::log(metres(best - 1)), y1 = std::log(metres(best)),
                 y2 = std::log(metres(best + 1));
    const double curvature = y0 - 2 * y1 + y2;
    if (curvature > 0) log_g += 0.5 * std::log(options.ratio) * (y0 - y2) / curvature;
  }
  out.success = true;
  out.gsd_m_per_px = std::exp(log_g);
  out.boxes = out.ladder[best].boxes;
  out.median_length_px = out.ladder[best].median_length_px;
  out.message = fmt::format(
      "GSD estimate: {:.3f} m/px (moving boxes smallest in metres there: median {:.1f} m; {} "
      "boxes in the first {} frames)",
      out.gsd_m_per_px, metres(best), out.boxes, used.size());
  return out;
}

}  // namespace aerostack
