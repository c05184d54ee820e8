#include "aerostack/cli/run_report.h"

#include <cmath>
#include <filesystem>

#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "aerostack/evaluation/report.h"
#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"

namespace aerostack::cli {

namespace fs = std::filesystem;

std::string FormatRunSummary(const PipelineConfig& config, const PipelineRunSummary& s) {
  std::string out = fmt::format(
      "frames {}  time {:.2f} s  {:.1f} fps  method {}  stacking {}  gsd {:.3f} m/px\n", s.frames,
      s.seconds, s.fps, ToString(config.pipeline.method), ToString(config.pipeline.stacking),
      config.pipeline.gsd_m_per_px);
  const double n = s.frames > 0 ? static_cast<double>(s.frames) : 1.0;
  out += "per-stage ms/frame:";
  for (const auto& [stage, ms] : s.stage_ms.totals()) out += fmt::format("  {} {:.2f}", stage, ms / n);
  out += fmt::format("  (waiting for input {:.2f}, output {:.2f})\n", s.read_ms / n, s.output_ms / n);
  out += fmt::format("detections {} ({:.2f}/frame)  patches {} of which from stacks {}", s.detections,
                     s.detections / n, s.patches, s.stacked_patches);
  if (s.unregistered_frames > 0) out += fmt::format("  unregistered frames {}", s.unregistered_frames);
  return out + "\n";
}

std::vector<std::string> InputProblemLines(const PipelineRunSummary& s, const std::string& input) {
  std::vector<std::string> lines;
  if (s.skipped_frames > 0) {
    lines.push_back(fmt::format("{}: {} frame{} did not decode and {} skipped: {}", input,
                                s.skipped_frames, s.skipped_frames == 1 ? "" : "s",
                                s.skipped_frames == 1 ? "was" : "were",
                                FormatFrameRanges(s.skipped)));
  }
  if (!s.truncation_message.empty()) lines.push_back(s.truncation_message);
  const FfmpegLogCounts& log = s.decoder_log;
  if (log.errors + log.warnings > 0) {
    std::string text = "the decoder reported ";
    if (log.errors > 0) text += fmt::format("{} error{}", log.errors, log.errors == 1 ? "" : "s");
    if (log.errors > 0 && log.warnings > 0) text += " and ";
    if (log.warnings > 0) {
      text += fmt::format("{} warning{}", log.warnings, log.warnings == 1 ? "" : "s");
    }
    text += " (-v shows each";
    text += log.last_error.empty() ? ")" : fmt::format("; the last: '{}')", log.last_error);
    if (lines.empty()) {
      lines.push_back(fmt::format("{}: {}; every frame decoded", input, text));
    } else {
      lines.front() += "; " + text;
    }
  }
  if (s.timing.irregular_timing()) lines.push_back(input + ": " + s.timing.Message());
  if (s.timestamps_repaired > 0) {
    lines.push_back(fmt::format(
        "{}: {} frame timestamp{} missing or not after the previous frame's; those frames' "
        "times follow the frame rate",
        input, s.timestamps_repaired, s.timestamps_repaired == 1 ? " was" : "s were"));
  }
  return lines;
}

std::string FormatRunSummaryJson(const PipelineConfig& config, const PipelineRunSummary& s,
                                 const std::string& input) {
  const auto us = [](double s) { return std::round(s * 1e6) / 1e6; };
  const auto ranges = [](const std::vector<FrameRange>& rs) {
    nlohmann::json a = nlohmann::json::array();
    for (const FrameRange& r : rs) a.push_back({r.first, r.last});
    return a;
  };
  nlohmann::json j;
  j["input"] = input;
  j["method"] = ToString(config.pipeline.method);
  j["stacking"] = ToString(config.pipeline.stacking);
  j["gsd_m_per_px"] = config.pipeline.gsd_m_per_px;
  j["fps"] = config.pipeline.fps;
  j["frames_processed"] = s.frames;
  j["last_frame"] = s.last_frame;
  j["seconds"] = s.seconds;
  j["detections"] = s.detections;
  j["interrupted"] = s.interrupted;
  j["unregistered_frames"] = s.unregistered_frames;
  j["skipped_frames"] = s.skipped_frames;
  j["skipped"] = ranges(s.skipped);
  j["truncated"] = !s.truncation_message.empty();
  if (!s.truncation_message.empty()) j["truncation"] = s.truncation_message;
  j["decoder_errors"] = s.decoder_log.errors;
  j["decoder_warnings"] = s.decoder_log.warnings;
  j["timing"] = {{"irregular", s.timing.irregular_timing()},
                 {"intervals", s.timing.intervals},
                 {"base_interval_s", us(s.timing.base_interval_s)},
                 {"mean_interval_s", us(s.timing.mean_interval_s)},
                 {"irregular_intervals", s.timing.irregular},
                 {"gaps", s.timing.gaps},
                 {"gap_after", ranges(s.timing.gap_after)},
                 {"longest_interval_s", us(s.timing.longest_interval_s)},
                 {"timestamps_repaired", s.timestamps_repaired}};
  return j.dump() + "\n";
}

EvaluationResult ScoreRun(const EvaluationOptions& options, const GroundTruth& gt,
                          const PipelineRunSummary& run) {
  // Ground truth beyond the processed frames (a shorter or truncated video,
  // --max-frames) is not scored: those frames were never seen.
  EvaluationOptions scored = options;
  const int last_processed =
      run.last_frame >= 0 ? run.last_frame : static_cast<int>(run.frames) - 1;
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
