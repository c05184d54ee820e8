#include "aerostack/evaluation/eval_report.h"

#include <fmt/core.h>

#include <algorithm>

#include "aerostack/evaluation/detection_files.h"
#include "aerostack/evaluation/frame_times.h"
#include "aerostack/evaluation/merge_speed.h"
#include "aerostack/evaluation/report.h"
#include "aerostack/evaluation/score_sweep.h"
#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/evaluation/tracking_metrics.h"
#include "aerostack/tracking/track_file.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"

namespace aerostack {

EvalReport BuildEvalReport(const EvaluationOptions& options, const GroundTruth& gt,
                           const EvalReportRequest& request) {
  AEROSTACK_CHECK(request.names.size() == request.det_paths.size());
  EvalReport report;
  std::vector<ResultColumn> columns;
  nlohmann::json json_columns = nlohmann::json::array();
  const bool by_speed = !request.speed_edges.empty();
  std::vector<std::string> speed_lines;
  std::vector<std::pair<std::string, TrackingResult>> tracking_columns;
  std::vector<std::string> track_speed_lines;
  bool gt_checked = request.tracking;
  if (request.tracking) CheckTrackingGroundTruth(gt, request.gt_path);
  const bool gt_has_ids = std::all_of(gt.objects.begin(), gt.objects.end(), [](const GtObject& o) {
    return o.has_id && (o.id >= 0 || !o.consider);
  });
  for (size_t i = 0; i < request.det_paths.size(); ++i) {
    const std::string& path = request.det_paths[i];
    const std::string& name = request.names[i];
    std::vector<FrameDetections> detections = ReadDetectionsFile(path, request.one_based);
    std::vector<TrackSummary> tracks;
    if (!request.track_paths.empty()) tracks = ReadTrackFile(request.track_paths[i]);
    if (request.frames_by_time_fps > 0) {
      RenumberFramesByTime(request.frames_by_time_fps, path, &detections, &tracks);
    }
    const SequenceEvaluation e = EvaluateSequence(options, gt, detections);
    if (e.detections_outside_gt > 0) {
      LogWarning(
          "{}: {} detections on {} frames outside the ground truth's frames {}..{} were not "
          "scored (wrong file pair, or a 0/1-based frame mix-up? see --one-based)",
          path, e.detections_outside_gt, e.detection_frames_outside_gt, e.gt_first_frame,
          e.gt_last_frame);
    }
    if (e.result.frames == 0) LogWarning("{}: no frame was evaluated", path);
    columns.push_back({name, e.result});
    nlohmann::json j = ResultToJson(e.result);
    j["name"] = name;
    j["det"] = path;
    j["first_frame"] = e.first_frame;
    j["last_frame"] = e.last_frame;
    j["detections_outside_gt"] = e.detections_outside_gt;
    if (by_speed) {
      const MergeSpeedBins bins = BinMergedBySpeed(options, gt, detections, request.speed_edges,
                                                   request.merged_speed_window);
      j["merged_by_speed"] = {{"edges_px_per_frame", bins.edges},
                              {"counts", bins.counts},
                              {"unknown", bins.unknown},
                              {"window_frames", request.merged_speed_window}};
      speed_lines.push_back(name + ": " + FormatMergeSpeedBins(bins, request.merged_speed_window));
    }
    const bool has_tracks = std::any_of(detections.begin(), detections.end(), [](const auto& fd) {
      return std::any_of(fd.detections.begin(), fd.detections.end(),
                         [](const Detection& d) { return d.id >= 0; });
    });
    if (request.tracking || (has_tracks && gt_has_ids)) {
      if (!gt_checked) CheckTrackingGroundTruth(gt, request.gt_path);
      gt_checked = true;
      const TrackingResult t = EvaluateTracking(options, gt, detections, path);
      tracking_columns.push_back({name, t});
      j["tracking"] = {{"mota", t.mota},
                       {"motp", t.motp},
                       {"idf1", t.idf1},
                       {"idp", t.idp},
                       {"idr", t.idr},
                       {"hota", t.hota},
                       {"deta", t.deta},
                       {"assa", t.assa},
                       {"loca", t.loca},
                       {"id_switches", t.id_switches},
                       {"id_switches_per_100_gt_tracks",
                        t.gt_tracks > 0 ? 100.0 * t.id_switches / t.gt_tracks : 0.0},
                       {"fragmentations", t.fragmentations},
                       {"mostly_tracked", t.mostly_tracked},
                       {"partially_tracked", t.partially_tracked},
                       {"mostly_lost", t.mostly_lost},
                       {"gt_tracks", t.gt_tracks},
                       {"predicted_tracks", t.predicted_tracks},
                       {"untracked_detections", t.untracked},
                       {"hota_alpha", t.hota_alpha}};
    }
    if (!request.track_paths.empty()) {
      const TrackSpeedOptions& speed = request.track_speed;
      const TrackSpeedResult ts =
          CompareTrackSpeeds(options, gt, detections, tracks, request.track_homographies, speed);
      track_speed_lines.push_back(name + ": " + FormatTrackSpeedLine(speed, ts));
      j["track_speed"] = {{"tracks", ts.rows.size()},
                          {"mae_kmh", ts.mae_kmh},
                          {"max_abs_kmh", ts.max_abs_kmh},
                          {"mean_relative", ts.mean_relative},
                          {"mean_abs_relative", ts.mean_abs_relative},
                          {"max_abs_relative", ts.max_abs_relative},
                          {"gt_step_s", speed.gt_step_s},
                          {"gt_min_visibility", speed.gt_min_visibility},
                          {"shorter", ts.shorter},
                          {"unmatched", ts.unmatched},
                          {"min_duration_s", request.track_speed.min_duration_s}};
      nlohmann::json rows = nlohmann::json::array();
      for (const TrackSpeedRow& row : ts.rows) {
        rows.push_back({{"track_id", row.track_id},
                        {"gt_id", row.gt_id},
                        {"duration_s", row.duration_s},
                        {"speed_kmh", row.speed_kmh},
                        {"gt_speed_kmh", row.gt_speed_kmh},
                        {"relative_error", (row.speed_kmh - row.gt_speed_kmh) / row.gt_speed_kmh}});
      }
      j["track_speed"]["rows"] = std::move(rows);
    }
    json_columns.push_back(std::move(j));
  }
  report.text = FormatResultTable(columns);
  for (const std::string& line : speed_lines) report.text += line + "\n";
  if (!tracking_columns.empty()) report.text += "\n" + FormatTrackingTable(tracking_columns);
  for (const std::string& line : track_speed_lines) report.text += line + "\n";
  if (!request.thresholds.empty()) {
    const std::vector<FrameDetections> det =
        ReadDetectionsFile(request.det_paths[0], request.one_based);
    const std::vector<ScoreSweepRow> rows =
        SweepScoreThreshold(options, gt, det, request.thresholds);
    report.text +=
        fmt::format("\nscore threshold sweep of {} (detections with score >= threshold):\n{}",
                    request.det_paths[0], FormatScoreSweep(rows));
    nlohmann::json sweep = nlohmann::json::array();
    for (const ScoreSweepRow& r : rows) {
      nlohmann::json j = ResultToJson(r.result);
      j["threshold"] = r.threshold;
      j["detections_per_frame"] = r.detections_per_frame;
      sweep.push_back(std::move(j));
    }
    json_columns[0]["score_sweep"] = std::move(sweep);
    if (request.sweep_blocks > 0) {
      const std::vector<FoldCalibration> folds = CalibrateThresholdTwoFold(
          options, gt, det, request.thresholds, request.sweep_blocks, request.target_recall);
      report.text += FormatFoldCalibration(folds, request.sweep_blocks, request.target_recall);
      nlohmann::json jf = nlohmann::json::array();
      for (const FoldCalibration& c : folds) {
        nlohmann::json j{{"fold", c.fold}, {"found", c.found}};
        if (c.found) {
          j["threshold"] = c.threshold;
          j["calibration"] = ResultToJson(c.calibration);
          j["held_out"] = ResultToJson(c.held_out);
        }
        jf.push_back(std::move(j));
      }
      json_columns[0]["folds"] = {{"block_frames", request.sweep_blocks},
                                  {"target_recall", request.target_recall},
                                  {"folds", std::move(jf)}};
    }
  }

  nlohmann::json& out = report.json;
  if (json_columns.size() == 1) {
    out = json_columns[0];
  } else {
    out["columns"] = json_columns;
  }
  out["gt"] = request.gt_path;
  out["iou_threshold"] = options.iou_threshold;
  out["dnc_overlap"] = std::string(ToString(options.dnc_overlap));
  return report;
}

}  // namespace aerostack
