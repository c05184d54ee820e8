#include "aerostack/evaluation/eval_report.h"

#include <fmt/core.h>

#include "aerostack/evaluation/detection_files.h"
#include "aerostack/evaluation/merge_speed.h"
#include "aerostack/evaluation/report.h"
#include "aerostack/evaluation/score_sweep.h"
#include "aerostack/evaluation/sequence_evaluation.h"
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
  for (size_t i = 0; i < request.det_paths.size(); ++i) {
    const std::string& path = request.det_paths[i];
    const std::string& name = request.names[i];
    const std::vector<FrameDetections> detections = ReadDetectionsFile(path, request.one_based);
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
    json_columns.push_back(std::move(j));
  }
  report.text = FormatResultTable(columns);
  for (const std::string& line : speed_lines) report.text += line + "\n";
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
