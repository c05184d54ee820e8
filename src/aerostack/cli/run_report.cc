#include "aerostack/cli/run_report.h"

#include <filesystem>

#include <fmt/core.h>
#include <toml++/toml.h>

#include "aerostack/evaluation/report.h"
#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"

namespace aerostack::cli {

namespace fs = std::filesystem;

std::string FormatRunSummary(const PipelineConfig& config, const PipelineRunSummary& s) {
  std::string out = fmt::format(
      "frames {}  time {:.2f} s  {:.1f} fps  method {}  stacking {}\n", s.frames, s.seconds, s.fps,
      ToString(config.pipeline.method), ToString(config.pipeline.stacking));
  const double n = s.frames > 0 ? static_cast<double>(s.frames) : 1.0;
  out += "per-stage ms/frame:";
  for (const auto& [stage, ms] : s.stage_ms.totals()) out += fmt::format("  {} {:.2f}", stage, ms / n);
  out += fmt::format("  (waiting for input {:.2f}, output {:.2f})\n", s.read_ms / n, s.output_ms / n);
  out += fmt::format("detections {} ({:.2f}/frame)  patches {} of which from stacks {}", s.detections,
                     s.detections / n, s.patches, s.stacked_patches);
  if (s.unregistered_frames > 0) out += fmt::format("  unregistered frames {}", s.unregistered_frames);
  return out + "\n";
}

EvaluationResult ScoreRun(const EvaluationOptions& options, const GroundTruth& gt,
                          const PipelineRunSummary& run) {
  // Ground truth beyond the processed frames (a shorter or truncated video,
  // --max-frames) is not scored: those frames were never seen.
  EvaluationOptions scored = options;
  const int last_processed = static_cast<int>(run.frames) - 1;
  if (gt.MaxFrame() > last_processed &&
      (scored.last_frame < 0 || scored.last_frame > last_processed)) {
    LogWarning("ground truth reaches frame {} but only frames 0..{} were processed; scoring those",
               gt.MaxFrame(), last_processed);
    scored.last_frame = last_processed;
  }
  const SequenceEvaluation e = EvaluateSequence(scored, gt, run.frames_out);
  if (e.detections_outside_gt > 0) {
    LogInfo("{} detections on {} frames outside the ground truth's annotated range were not scored",
            e.detections_outside_gt, e.detection_frames_outside_gt);
  }
  return e.result;
}

std::string FormatMetricsTable(const EvaluationOptions& options, const GroundTruth& gt,
                               const std::vector<std::pair<std::string, const PipelineRunSummary*>>& runs) {
  std::vector<ResultColumn> columns;
  for (const auto& [name, run] : runs) columns.push_back({name, ScoreRun(options, gt, *run)});
  return FormatResultTable(columns);
}

void ApplySimulatedScene(const std::string& dir, const PipelineFlags& flags, AllOptions* options) {
  const fs::path scene = fs::path(dir) / "scene.toml";
  std::error_code ec;
  if (!fs::exists(scene, ec)) return;
  toml::table t;
  try {
    t = toml::parse_file(scene.string());
  } catch (const toml::parse_error& e) {
    throw Error(scene.string() + ": invalid TOML: " + std::string(e.description()));
  }
  const auto* sim = t["simulation"].as_table();
  if (sim == nullptr) return;
  const bool gsd_auto = flags.gsd && *flags.gsd == "auto";
  if (!options->gsd_given && !gsd_auto) {
    if (auto gsd = (*sim)["gsd_m_per_px"].value<double>()) {
      options->pipeline.pipeline.gsd_m_per_px = *gsd;
      options->gsd_given = true;
    }
  }
  if (!flags.fps) {
    if (auto fps = (*sim)["fps"].value<double>()) options->pipeline.pipeline.fps = *fps;
  }
  options->pipeline.Check();
}

}  // namespace aerostack::cli
