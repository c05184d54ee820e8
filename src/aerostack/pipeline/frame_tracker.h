// The tracker of a pipeline run (tracking/tracker.h) fed each frame's
// result: the command's runner and the Python module share it, so that both
// give the same track ids. With tracking.tracker = off it does nothing.
#pragma once

#include <memory>
#include <vector>

#include "aerostack/pipeline/pipeline.h"
#include "aerostack/tracking/tracker.h"

namespace aerostack {

class FrameTracker {
 public:
  // Takes the tracking options, GSD and frame rate of `config`. With
  // tracks_only (the output is the tracks, not every detection), a
  // confirmed track's detections take its filtered box when
  // tracking.filtered_boxes is on; otherwise they keep the detector's.
  explicit FrameTracker(const PipelineConfig& config, bool tracks_only = false);

  bool enabled() const { return tracker_ != nullptr; }
  // Forgets every track (a new clip follows); ids start at 1 again.
  void Reset();
  // Sets the track ids and track state of result->detections (-1: no
  // confirmed track) and appends the tracks that ended to *finished.
  void Update(FrameResult* result, std::vector<TrackSummary>* finished);
  // End of input: appends every confirmed track to *finished.
  void Finish(std::vector<TrackSummary>* finished);
  // Recent paths of the live tracks, for drawing (empty when disabled).
  std::vector<TrackTrail> Trails() const;

 private:
  TrackingOptions options_;
  double gsd_m_per_px_, fps_;
  std::unique_ptr<Tracker> tracker_;
};

}  // namespace aerostack
