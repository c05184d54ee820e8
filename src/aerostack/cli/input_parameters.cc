#include "aerostack/cli/input_parameters.h"

#include <vector>

#include "aerostack/cli/run_report.h"
#include "aerostack/pipeline/gsd_estimate.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"

namespace aerostack::cli {

void ResolveInputParameters(const std::string& input, const FrameSource& source,
                            const PipelineFlags& flags, AllOptions* options) {
  PipelineOptions& p = options->pipeline.pipeline;
  if (options->input.fps <= 0 && !flags.fps) {
    const double fps = source.fps();
    if (fps >= kMinPlausibleFps && fps <= kMaxPlausibleFps) {
      p.fps = fps;
    } else {
      LogWarning("{}: frame rate {} Hz is implausible; using {} Hz (set --fps)", input, fps, p.fps);
    }
  }
  if (source.sidecar_dir()) ApplySimulatedScene(*source.sidecar_dir(), flags, options);
  if (options->gsd_given) return;

  auto reader = FrameSource::Open(input, options->input);
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  try {
    while (static_cast<int>(frames.size()) < options->gsd_estimate.frames && reader->Read(&frame)) {
      frames.push_back(frame.clone());
    }
  } catch (const Error& e) {
    // The run itself meets the same frame and reports it, after the frames
    // before it are processed and written; the estimate uses those.
    LogDebug("GSD estimate: reading stopped after {} frames: {}", frames.size(), e.what());
  }
  const GsdEstimate estimate = EstimateGsd(options->gsd_estimate, options->pipeline, frames);
  for (const GsdHypothesisResult& h : estimate.ladder) {
    LogDebug("GSD hypothesis {:.3f} m/px: {} positive detections, mean best score {:.2f}",
             h.hypothesis_m_per_px, h.detections, h.evidence);
  }
  for (const GsdHypothesisResult& h : estimate.fine) {
    LogDebug("GSD fine hypothesis {:.3f} m/px: {} positive detections, mean best score {:.2f}",
             h.hypothesis_m_per_px, h.detections, h.evidence);
  }
  if (estimate.success) {
    p.gsd_m_per_px = estimate.gsd_m_per_px;
    LogInfo("{}", estimate.message);
  } else {
    LogWarning("{}: {}; using {} m/px (set --gsd)", input, estimate.message, p.gsd_m_per_px);
  }
  options->pipeline.Check();
}

}  // namespace aerostack::cli
