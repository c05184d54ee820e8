// `aerostack eval --gt GT --det DET [--det DET2 ...]`: scores detection files
// against ground truth with the paper's metrics (evaluation/metrics.h) and
// prints a Table-2-style table, one column per detection file (e.g. without
// and with stacking side by side). --json FILE writes the numbers: one file
// gives an object with the keys tp fp fn precision recall f_score n_moda
// n_modp (and more); several give {"gt":..,"columns":[{"name":..,"det":..,
// ...}, ...]}. --score-sweep A:B:STEP adds precision and recall as the
// score threshold varies (evaluation/score_sweep.h), and --sweep-blocks N a
// two-fold check of the threshold chosen for --target-recall.
// --merged-by-speed EDGES bins the merged detections by the relative speed
// of the vehicles they hold (evaluation/merge_speed.h). Tracking metrics
// (evaluation/tracking_metrics.h) follow when the detections carry track ids
// and the ground truth has object ids (--tracking requires them); --tracks
// FILE with --homographies compares track speeds (evaluation/track_speed.h).
// --frames-by-time scores a run on a re-timed copy of the clip
// (evaluation/frame_times.h).
#include <fmt/core.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "aerostack/cli/command_registry.h"
#include "aerostack/evaluation/eval_report.h"
#include "aerostack/evaluation/moving_filter.h"
#include "aerostack/evaluation/report.h"
#include "aerostack/evaluation/score_sweep.h"
#include "aerostack/evaluation/track_speed.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/io/homography_io.h"
#include "aerostack/util/atomic_file.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"
#include "aerostack/util/options.h"

namespace aerostack::cli {
namespace {

struct EvalState {
  std::string gt;
  std::vector<std::string> det;
  std::vector<std::string> names;
  std::string dnc_classes = "motorcycle,bicycle,pedestrian";
  bool one_based = false;
  double iou = EvaluationOptions{}.iou_threshold;
  std::string frames;
  std::string dnc_overlap = std::string(ToString(EvaluationOptions{}.dnc_overlap));
  std::string modp = std::string(ToString(EvaluationOptions{}.modp_convention));
  std::string json;
  // Score only frames where each object moves (moving_filter.h).
  std::optional<double> moving_kmh;
  std::string homographies;
  MovingFilterOptions moving;
  // Score threshold sweep of a single --det file (score_sweep.h).
  std::string score_sweep;
  int sweep_blocks = 0;  // 0 = no two-fold check
  double target_recall = 0.95;
  // Merged detections binned by relative speed (merge_speed.h).
  std::string merged_by_speed;
  int merged_speed_window = 10;
  // Tracking metrics and track speeds.
  bool tracking = false;
  std::vector<std::string> tracks;  // one --tracks file per --det file
  double min_track_s = TrackSpeedOptions{}.min_duration_s;
  double gt_step_s = TrackSpeedOptions{}.gt_step_s;
  double gt_min_visibility = TrackSpeedOptions{}.gt_min_visibility;
  // Renumber the detections' frames to the ground truth's by t_s (frame_times.h).
  bool frames_by_time = false;
};

std::vector<std::string> ColumnNames(const EvalState& s) {
  if (!s.names.empty()) {
    if (s.names.size() != s.det.size()) {
      throw Error(
          fmt::format("--name given {} times for {} --det files", s.names.size(), s.det.size()));
    }
    return s.names;
  }
  std::vector<std::string> names;
  std::set<std::string> seen;
  bool unique = true;
  for (const auto& d : s.det) {
    names.push_back(std::filesystem::path(d).stem().string());
    unique = unique && seen.insert(names.back()).second;
  }
  return unique ? names : s.det;
}

int RunEval(const EvalState& s) {
  EvaluationOptions options;
  {
    OptionSet set(EvaluationOptions::kSection);
    options.DescribeFields(&set);
    set.SetFromText("dnc_overlap", s.dnc_overlap);
    set.SetFromText("modp_convention", s.modp);
  }
  options.iou_threshold = s.iou;
  if (!s.frames.empty()) ParseFrameRange(s.frames, "--frames", &options);
  options.Check();
  GroundTruthReadOptions read;
  read.one_based = s.one_based;
  read.dnc_classes = ParseClassList(s.dnc_classes, "--dnc-class");
  if (!s.json.empty()) CheckWritableOutputPath(s.json);

  if (s.moving_kmh.has_value() && s.homographies.empty()) {
    throw Error(
        "--moving-kmh and --homographies go together (the camera motion gives the ground speed)");
  }
  if (!s.tracks.empty() && s.tracks.size() != s.det.size()) {
    throw Error(
        fmt::format("--tracks given {} times for {} --det files", s.tracks.size(), s.det.size()));
  }
  if (!s.homographies.empty() && !s.moving_kmh && s.tracks.empty()) {
    throw Error("--homographies is for --moving-kmh or --tracks");
  }
  if (!s.tracks.empty() && s.homographies.empty()) {
    throw Error("--tracks needs --homographies (the camera motion gives the ground truth's speed)");
  }
  if (!(s.gt_step_s >= 0) || !std::isfinite(s.gt_step_s)) {
    throw Error(fmt::format("--gt-step-s must be >= 0, got {}", s.gt_step_s));
  }
  if (!(s.gt_min_visibility >= 0 && s.gt_min_visibility <= 1)) {
    throw Error(fmt::format("--gt-min-visibility must be in [0, 1], got {}", s.gt_min_visibility));
  }
  if (s.frames_by_time && (!(s.moving.fps > 0) || !std::isfinite(s.moving.fps))) {
    throw Error(fmt::format("--frames-by-time needs --fps > 0, got {}", s.moving.fps));
  }
  GroundTruth gt = ReadGroundTruth(s.gt, read);
  if (gt.objects.empty()) LogWarning("{}: ground truth holds no boxes", s.gt);
  if (s.moving_kmh) {
    MovingFilterOptions moving = s.moving;
    moving.min_speed_kmh = *s.moving_kmh;
    const MovingFilterResult marked =
        MarkStationaryDoNotCare(ReadHomographies(s.homographies), moving, &gt);
    std::printf("%s\n", FormatMovingFilterLine(moving, marked).c_str());
  }
  std::vector<double> thresholds;
  if (!s.score_sweep.empty()) {
    if (s.det.size() != 1) throw Error("--score-sweep takes exactly one --det file");
    thresholds = ParseThresholdList(s.score_sweep, "--score-sweep");
  } else if (s.sweep_blocks != 0) {
    throw Error("--sweep-blocks needs --score-sweep");
  }
  if (s.sweep_blocks < 0 || s.sweep_blocks > 1000000) {
    throw Error(fmt::format("--sweep-blocks {}: must be in [1, 1000000] frames", s.sweep_blocks));
  }
  if (!(s.target_recall > 0 && s.target_recall <= 1)) {
    throw Error(fmt::format("--target-recall {}: must be in (0, 1]", s.target_recall));
  }
  EvalReportRequest request;
  request.gt_path = s.gt;
  request.det_paths = s.det;
  request.names = ColumnNames(s);
  request.one_based = s.one_based;
  if (!s.merged_by_speed.empty()) {
    request.speed_edges = ParseThresholdList(s.merged_by_speed, "--merged-by-speed");
  }
  request.merged_speed_window = s.merged_speed_window;
  request.thresholds = std::move(thresholds);
  request.sweep_blocks = s.sweep_blocks;
  request.target_recall = s.target_recall;
  request.tracking = s.tracking;
  request.track_paths = s.tracks;
  if (!s.tracks.empty()) request.track_homographies = ReadHomographies(s.homographies);
  request.track_speed = {s.moving.gsd_m_per_px, s.moving.fps, s.min_track_s, s.gt_step_s,
                         s.gt_min_visibility};
  if (s.frames_by_time) request.frames_by_time_fps = s.moving.fps;
  const EvalReport report = BuildEvalReport(options, gt, request);
  std::fputs(report.text.c_str(), stdout);
  if (!s.json.empty()) WriteFileAtomically(s.json, report.json.dump(2) + "\n");
  return 0;
}

CommandRun SetUp(CLI::App* sub) {
  auto s = std::make_shared<EvalState>();
  sub->add_option("--gt", s->gt, "ground-truth file (MOT gt or frame,x,y,w,h)")->required();
  sub->add_option("--det", s->det,
                  "detection file(s), MOT CSV or .jsonl; several print side by side")
      ->required();
  sub->add_option("--name", s->names, "column name per --det file (default: file stem)");
  sub->add_option("--dnc-class", s->dnc_classes,
                  "classes treated as do-not-care, comma-separated, or none")
      ->capture_default_str();
  sub->add_flag("--one-based", s->one_based, "frame numbers in GT and detections start at 1");
  sub->add_option("--iou", s->iou, "minimum IoU of a true positive")->capture_default_str();
  sub->add_option("--frames", s->frames, "evaluated frames A:B (0-based, inclusive), A: or :B");
  sub->add_option("--dnc-overlap", s->dnc_overlap,
                  "unmatched detection excused by a do-not-care box: kernel (IoU >= --iou) | any")
      ->capture_default_str();
  sub->add_option("--modp", s->modp,
                  "N-MODP convention reported first: f4de (skip frames without matches) | clear")
      ->capture_default_str();
  sub->add_option("--json", s->json, "also write the results as JSON to this file");
  sub->add_option("--moving-kmh", s->moving_kmh,
                  "score only boxes whose ground speed is at least this (slower ones become "
                  "do-not-care); needs --homographies");
  sub->add_option("--homographies", s->homographies,
                  "camera motion for --moving-kmh and --tracks: 'frame h11 .. h33' per frame, as "
                  "written by `detect --write-homographies` or `simulate`");
  sub->add_flag("--tracking", s->tracking,
                "require tracking metrics (ground truth with ids); without it they are computed "
                "when both files carry ids");
  sub->add_option("--tracks", s->tracks,
                  "finished tracks file per --det (from `detect --tracks`): compares track "
                  "speeds with the ground truth's; needs --homographies");
  sub->add_option("--min-track-s", s->min_track_s,
                  "with --tracks: compare tracks at least this long, s")
      ->capture_default_str();
  sub->add_option("--gt-step-s", s->gt_step_s,
                  "with --tracks: shortest step of the ground truth's path, s (0 = every frame; "
                  "0.5 keeps the pixel grid of the boxes out of the speeds)")
      ->capture_default_str();
  sub->add_option("--gt-min-visibility", s->gt_min_visibility,
                  "with --tracks: leave ground-truth boxes less visible than this (0-1, the MOT "
                  "visibility column) out of its path")
      ->capture_default_str();
  sub->add_flag("--frames-by-time", s->frames_by_time,
                "the --det files (JSON Lines with t_s) come from a copy of the clip with dropped "
                "frames or a variable rate: score each frame as the ground-truth frame "
                "round(t_s * --fps)");
  sub->add_option("--gsd", s->moving.gsd_m_per_px,
                  "ground sampling distance for --moving-kmh and --tracks, m/px")
      ->capture_default_str();
  sub->add_option("--fps", s->moving.fps, "frame rate for --moving-kmh and --tracks")
      ->capture_default_str();
  sub->add_option("--moving-window", s->moving.window_frames,
                  "frames over which --moving-kmh measures the speed")
      ->capture_default_str();
  sub->add_option("--score-sweep", s->score_sweep,
                  "also score the detections with score >= t for t in A:B:STEP (or t1,t2,..); "
                  "one --det only");
  sub->add_option("--sweep-blocks", s->sweep_blocks,
                  "with --score-sweep: two-fold check over alternating blocks of N frames of the "
                  "threshold chosen for --target-recall");
  sub->add_option("--target-recall", s->target_recall,
                  "recall the --sweep-blocks check chooses the threshold for")
      ->capture_default_str();
  sub->add_option("--merged-by-speed", s->merged_by_speed,
                  "also count merged detections by their vehicles' relative image speed, px/frame: "
                  "bin edges t1,t2,... or A:B:STEP");
  sub->add_option("--merged-speed-window", s->merged_speed_window,
                  "frames before and after over which --merged-by-speed measures each velocity")
      ->capture_default_str();
  return [s] { return RunEval(*s); };
}

const CommandRegistrar kRegistrar{
    "eval", "Score detections against ground truth (Table 2: P, R, f, N-MODA, N-MODP)", SetUp};

}  // namespace
}  // namespace aerostack::cli
