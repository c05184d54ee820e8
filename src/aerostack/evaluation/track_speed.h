// Speed accuracy of finished tracks against ground truth with ids and the
// true camera motion (e.g. the simulator's gt_moving.txt and
// homographies.txt).
//
// Each track (tracking/track_file.h) is assigned the gt object its
// detections are most often mapped to (per frame, the detection metrics'
// mapping, metrics.h). The object's mean ground speed over the track's
// frames [first_frame, last_frame] is its centre's path -- in steps from a
// frame a where it is present to the first present frame b >= a + gt_step
// (the last step ends at its last present frame), the earlier centre carried
// by the chained homographies H_curr_from_prev -- over the time of those
// steps (frame / fps):
//   v_gt = sum |c_b - H_{b<-a} c_a| * gsd / sum (b - a) / fps * 3.6 km/h.
// Steps across a missing or unregistered (zero) homography are skipped. The
// error of a track is |mean_speed_kmh - v_gt|, its relative error
// (mean_speed_kmh - v_gt) / v_gt; tracks shorter than min_duration_s, or
// without a mapped gt object, are left out.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/geometry/homography.h"
#include "aerostack/io/detections.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/tracking/tracker.h"

namespace aerostack {

struct TrackSpeedOptions {
  double gsd_m_per_px = 0.3;
  double fps = 25.0;
  double min_duration_s = 2.0;  // shorter tracks are not compared
  // Shortest step of the ground-truth path, s (0 = every frame). Boxes on
  // the pixel grid move their centres by up to 1 px between frames, so a
  // path summed over single frames is longer than the one driven, by several
  // per cent at 1 px/frame; a step of 0.5 s makes that 0.1 % and cuts a
  // 10 m-radius turn's arc by less than 1 % [GUESS]. With 0.5 s and only
  // fully visible boxes the reference equals the simulator's exact image
  // speed within 1.3 % (docs/measurements.md). 0 keeps single frames.
  double gt_step_s = 0.5;
  // Ground-truth boxes less visible than this are left out of the path
  // (0 = all): a box cut by the frame border or an occluder has its centre
  // off the vehicle's, and moves at a different speed while the cut grows.
  double gt_min_visibility = 1.0;
};

struct TrackSpeedRow {
  int track_id = -1;
  int gt_id = -1;
  double duration_s = 0;
  double speed_kmh = 0;     // the track's mean speed
  double gt_speed_kmh = 0;  // the gt object's mean speed over the track's frames
};

struct TrackSpeedResult {
  std::vector<TrackSpeedRow> rows;
  long long shorter = 0;    // tracks shorter than min_duration_s
  long long unmatched = 0;  // long enough, but no gt object (or no gt motion) for them
  double mae_kmh = 0;       // mean |speed - gt speed| over rows (0 without rows)
  double max_abs_kmh = 0;
  double mean_relative = 0;      // mean (speed - gt) / gt over rows: the bias
  double mean_abs_relative = 0;  // mean |speed - gt| / gt over rows
  double max_abs_relative = 0;
};

TrackSpeedResult CompareTrackSpeeds(const EvaluationOptions& options, const GroundTruth& gt,
                                    const std::vector<FrameDetections>& detections,
                                    const std::vector<TrackSummary>& tracks,
                                    const std::map<int, Homography>& H_curr_from_prev,
                                    const TrackSpeedOptions& speed);

// "track speed: N tracks >= 2 s ..., MAE x km/h (max y), relative error
// mean +b %, mean |.| m % (max z %); ..." for reports.
std::string FormatTrackSpeedLine(const TrackSpeedOptions& speed, const TrackSpeedResult& result);

}  // namespace aerostack
