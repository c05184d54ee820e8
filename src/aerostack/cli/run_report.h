// Text reports shared by the subcommands that run the pipeline.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "aerostack/cli/pipeline_flags.h"
#include "aerostack/evaluation/metrics.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/pipeline/runner.h"

namespace aerostack::cli {

// Frames, achieved fps, per-stage milliseconds per frame.
std::string FormatRunSummary(const PipelineConfig& config, const PipelineRunSummary& summary);

// The input's problems, one warning line each (none for a clean input):
// frames that did not decode and were skipped, a truncated end (the decoder's
// message count joins the first of these two, or stands alone), irregular
// frame timing, repaired timestamps. `input` names the input.
std::vector<std::string> InputProblemLines(const PipelineRunSummary& summary,
                                           const std::string& input);

// The run as one JSON object (frames, time, detections, skipped frames,
// truncation, decoder messages, frame timing), for --summary-json.
std::string FormatRunSummaryJson(const PipelineConfig& config, const PipelineRunSummary& summary,
                                 const std::string& input);

// Scores each run against `gt`.
EvaluationResult ScoreRun(const EvaluationOptions& options, const GroundTruth& gt,
                          const PipelineRunSummary& run);

// A Table-2-style block: one column per named run, scored against `gt`.
std::string FormatMetricsTable(const EvaluationOptions& options, const GroundTruth& gt,
                               const std::vector<std::pair<std::string, const PipelineRunSummary*>>& runs);

// Takes the GSD and frame rate from DIR/scene.toml (written by `aerostack
// simulate`) unless the user gave them.
void ApplySimulatedScene(const std::string& dir, const PipelineFlags& flags, AllOptions* options);

}  // namespace aerostack::cli
