// The working scale: footage finer than pipeline.working_gsd_m_per_px (a low
// UAV, 0.05-0.1 m/px, cars 50-90 px long) is resampled once per frame so its
// vehicles have the size that the detector model, the stack sizes and the
// segmentation's structuring elements expect. The stages then run on the
// smaller frame (which is also faster) and every result is mapped back:
//   x_input = x_working * sx,   y_input = y_working * sy,
// with sx = input width / working width and sy likewise (both ~1/scale).
// Coarser footage is processed as it is.
#pragma once

#include "aerostack/pipeline/pipeline.h"

namespace aerostack {

// GSD the stages work at, m/px: max(gsd_m_per_px, working_gsd_m_per_px), or
// gsd_m_per_px when working_gsd_m_per_px is 0 (never resample).
double WorkingGsd(const PipelineOptions& options);
// Working px per input px, in (0, 1].
double WorkingScale(const PipelineOptions& options);

// Maps every coordinate of *result that the pipeline filled at the working
// scale (detections, motion vectors, stationary features, clusters, ROIs,
// H_curr_from_prev and the patches' image_from_patch) to input pixels.
void MapToInput(double sx, double sy, FrameResult* result);
// The motion part of MapToInput: x' = x * sx, y' = y * sy for every
// coordinate of *motion. With 1 / sx, 1 / sy it takes input pixels back to
// the working scale.
void ScaleMotion(double sx, double sy, MotionFrame* motion);

}  // namespace aerostack
