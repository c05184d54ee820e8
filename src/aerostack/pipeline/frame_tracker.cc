#include "aerostack/pipeline/frame_tracker.h"

namespace aerostack {

FrameTracker::FrameTracker(const PipelineConfig& config, bool tracks_only)
    : options_(config.tracking.ForOutput(tracks_only)),
      gsd_m_per_px_(config.pipeline.gsd_m_per_px),
      fps_(config.pipeline.fps) {
  Reset();
}

void FrameTracker::Reset() {
  tracker_.reset();
  if (options_.tracker != TrackerKind::kOff) {
    tracker_ = std::make_unique<Tracker>(options_, gsd_m_per_px_, fps_);
  }
}

void FrameTracker::Update(FrameResult* result, std::vector<TrackSummary>* finished) {
  if (!tracker_) return;
  tracker_->Update({result->frame, result->time_s, result->motion.registered,
                    result->motion.H_curr_from_prev, result->image_size},
                   &result->detections, finished);
}

void FrameTracker::Finish(std::vector<TrackSummary>* finished) {
  if (tracker_) tracker_->Finish(finished);
}

std::vector<TrackTrail> FrameTracker::Trails() const {
  return tracker_ ? tracker_->Trails() : std::vector<TrackTrail>{};
}

}  // namespace aerostack
