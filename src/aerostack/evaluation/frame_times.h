// Scores a run on a re-timed copy of a clip (frames dropped, variable frame
// rate) against the original clip's ground truth: the run's frames carry the
// decoder's indices (0, 1, 2, ... for the frames that exist) and their
// timestamps t_s (io/detections.h), the ground truth numbers the original
// frames at a constant rate. Each run frame is renumbered to the ground-truth
// frame at its time,
//   gt_frame = round(t_s * fps),
// and so are the first and last frames of the run's finished tracks (their
// durations and speeds are already in seconds). Ground-truth frames without a
// run frame then count as missed, as skipped frames do.
#pragma once

#include <vector>

#include "aerostack/io/detections.h"
#include "aerostack/tracking/tracker.h"

namespace aerostack {

// Renumbers `detections` (which must all carry time_s >= 0) and the first and
// last frames of `tracks` (may be null; each must be a frame of
// `detections`). `fps`: the ground truth's frame rate, Hz. Throws
// aerostack::Error, naming `source`, for a frame without a time, two frames
// at one ground-truth frame, or a track frame the detections do not list.
void RenumberFramesByTime(double fps, const std::string& source,
                          std::vector<FrameDetections>* detections,
                          std::vector<TrackSummary>* tracks);

}  // namespace aerostack
