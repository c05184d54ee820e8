// The frame rate and the GSD of an input, when the user does not state them:
// a simulated scene beside the frames states both; otherwise the frame rate
// comes from the source (a video's container; a missing or absurd one is
// reported) and the GSD is estimated from the footage's first seconds
// (pipeline/gsd_estimate.h), as `--gsd auto` asks explicitly. Footage with
// too few moving vehicles for an estimate gets the pipeline's default
// (0.3 m/px, the paper's footage), with a warning.
#pragma once

#include <string>

#include "aerostack/cli/option_sets.h"
#include "aerostack/cli/pipeline_flags.h"
#include "aerostack/io/frame_source.h"

namespace aerostack::cli {

// Frame rates outside this range are reported as absurd, Hz.
inline constexpr double kMinPlausibleFps = 1.0;
inline constexpr double kMaxPlausibleFps = 240.0;

// Fills options->pipeline.pipeline.fps and .gsd_m_per_px for `input`, whose
// source is `source`; the estimate reads the first frames of a second
// source opened on `input`. Logs what it chose and why.
void ResolveInputParameters(const std::string& input, const FrameSource& source,
                            const PipelineFlags& flags, AllOptions* options);

}  // namespace aerostack::cli
