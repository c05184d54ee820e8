// The report of `aerostack eval`: one Table-2-style column per detection file
// scored against one ground truth (report.h), optionally the merged
// detections binned by relative speed (merge_speed.h), tracking metrics
// (tracking_metrics.h), track speeds (track_speed.h) and a score-threshold
// sweep of the first file with its two-fold check (score_sweep.h); as text
// and as the JSON that `eval --json` writes.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/evaluation/track_speed.h"
#include "aerostack/geometry/homography.h"
#include "aerostack/io/ground_truth.h"

namespace aerostack {

struct EvalReportRequest {
  std::string gt_path;                 // named in the JSON
  std::vector<std::string> det_paths;  // detection files, one column each
  std::vector<std::string> names;      // column names, parallel to det_paths
  bool one_based = false;              // frame numbers of the detection files start at 1
  // Merged detections binned by their vehicles' relative speed: bin edges,
  // px/frame (empty = off), and the frames before and after over which each
  // velocity is measured.
  std::vector<double> speed_edges;
  int merged_speed_window = 10;
  // Score thresholds swept over det_paths[0] (empty = off); with
  // sweep_blocks > 0 also the two-fold check over blocks of that many frames
  // of the threshold chosen for target_recall.
  std::vector<double> thresholds;
  int sweep_blocks = 0;
  double target_recall = 0.95;
  // Tracking metrics (tracking_metrics.h): required (an error names the
  // ground truth when it lacks ids), else computed when both files carry ids.
  bool tracking = false;
  // Finished-track files, parallel to det_paths (empty = off), compared with
  // the ground truth's speeds through these homographies (track_speed.h).
  std::vector<std::string> track_paths;
  std::map<int, Homography> track_homographies;
  TrackSpeedOptions track_speed;
  // > 0: each file's frames (and its tracks') are renumbered to ground-truth
  // frames by their times at this frame rate, Hz (frame_times.h), for runs on
  // a copy of the clip with dropped frames or a variable frame rate.
  double frames_by_time_fps = 0;
};

struct EvalReport {
  std::string text;     // the table and the optional sections, as printed
  nlohmann::json json;  // one column: its object; several: {"columns": [...]}; plus gt, iou, dnc
};

// Reads each detection file, scores it against `gt` and assembles the
// report. Warns (logging.h) about detections outside the ground truth's
// frames and about files with no evaluated frame.
EvalReport BuildEvalReport(const EvaluationOptions& options, const GroundTruth& gt,
                           const EvalReportRequest& request);

}  // namespace aerostack
