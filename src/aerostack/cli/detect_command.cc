// `aerostack detect INPUT --out dets.csv [...]`: the main job. Reads a video
// file, an image folder or a pattern, runs the pipeline and writes every
// finished frame at once; prints a summary (frames, fps, per-stage times and,
// with ground truth, the paper's Table 2 metrics).
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <fmt/core.h>

#include "aerostack/cli/command_registry.h"
#include "aerostack/cli/input_parameters.h"
#include "aerostack/cli/pipeline_flags.h"
#include "aerostack/cli/run_report.h"
#include "aerostack/evaluation/moving_filter.h"
#include "aerostack/pipeline/runner.h"
#include "aerostack/util/atomic_file.h"
#include "aerostack/util/logging.h"
#include "aerostack/util/stop_signal.h"

namespace aerostack::cli {
namespace {

namespace fs = std::filesystem;

struct DetectFlags {
  std::string input;
  std::string out, json, video, gt, write_homographies, dump_motion, dump_stacks, summary_json;
  std::string tracks;
  bool tracks_only = false;
  std::vector<int> dump_frames;
  bool one_based = false, gt_one_based = false, no_progress = false;
  std::optional<int> first_frame, max_frames;
  std::optional<double> gt_moving_kmh;
  int gt_moving_window = MovingFilterOptions{}.window_frames;
  PipelineFlags pipeline;
};

CommandRun SetUp(CLI::App* sub) {
  auto f = std::make_shared<DetectFlags>();
  sub->add_option("input", f->input, "video file, image folder, or pattern like frames/%05d.png")
      ->required();
  sub->add_option("--out", f->out,
                  "detections as MOTChallenge CSV (frame,id,x,y,w,h,conf,-1,-1,-1)");
  sub->add_option("--json", f->json, "detections as JSON Lines, one object per frame");
  sub->add_option("--video", f->video, "annotated video (.mp4 or .avi)");
  sub->add_option("--summary-json", f->summary_json,
                  "the run's summary as JSON (frames, skipped frames, decoder messages, timing)");
  sub->add_option("--tracks", f->tracks,
                  "finished tracks as CSV (id,first_frame,last_frame,frames,duration_s,"
                  "mean_speed_kmh,max_speed_kmh,path_length_m)");
  sub->add_flag("--tracks-only", f->tracks_only,
                "write only detections with a track id (leave unconfirmed ones out), with the "
                "tracks' filtered boxes (tracking.filtered_boxes)");
  sub->add_option("--gt", f->gt,
                  "ground truth (MOT gt or frame,x,y,w,h) to score against; found automatically "
                  "beside frames written by `aerostack simulate`");
  sub->add_flag("--one-based", f->one_based, "write 1-based frame numbers in the CSV");
  sub->add_flag("--gt-one-based", f->gt_one_based, "the ground truth uses 1-based frames");
  sub->add_option("--gt-moving-kmh", f->gt_moving_kmh,
                  "score only ground-truth boxes whose ground speed, through the estimated camera "
                  "motion, is at least this; slower ones become do-not-care (for ground truth "
                  "that also labels stopped vehicles)");
  sub->add_option("--gt-moving-window", f->gt_moving_window,
                  "frames over which --gt-moving-kmh measures the speed")
      ->capture_default_str();
  sub->add_option("--first-frame", f->first_frame, "first frame to process (0-based)");
  sub->add_option("--max-frames", f->max_frames, "number of frames to process");
  sub->add_option("--write-homographies", f->write_homographies,
                  "estimated H_curr_from_prev per frame ('frame h11 .. h33')");
  sub->add_option("--dump-motion", f->dump_motion,
                  "folder for Fig. 3 views (features, motion vectors, clusters)");
  sub->add_option("--dump-stacks", f->dump_stacks, "folder for Fig. 1/5 views of the stacks");
  sub->add_option("--dump-frames", f->dump_frames, "frames to dump (default every 50th)");
  sub->add_flag("--no-progress", f->no_progress, "no progress line");
  AddPipelineFlags(sub, &f->pipeline);
  return [f] {
    AllOptions options;
    ApplyPipelineFlags(f->pipeline, &options);
    if (f->first_frame) options.input.first_frame = *f->first_frame;
    if (f->max_frames) options.input.max_frames = *f->max_frames;
    options.input.Check();
    auto source = FrameSource::Open(f->input, options.input);
    LogInfo("input: {}", source->Describe());
    if (f->out.empty() && f->json.empty() && f->video.empty()) {
      LogWarning("no --out, --json or --video given: detections are only counted");
    }

    ResolveInputParameters(f->input, *source, f->pipeline, &options);

    std::optional<GroundTruth> gt;
    std::string gt_path = f->gt;
    if (gt_path.empty() && source->sidecar_dir()) {
      const fs::path candidate = fs::path(*source->sidecar_dir()) / "gt_moving.txt";
      if (fs::exists(candidate)) gt_path = candidate.string();
    }
    if (!gt_path.empty()) {
      GroundTruthReadOptions gt_options;
      gt_options.one_based = f->gt_one_based;
      gt = ReadGroundTruth(gt_path, gt_options);
      if (options.input.first_frame > 0) {
        for (auto& o : gt->objects) o.frame -= options.input.first_frame;
        std::erase_if(gt->objects, [](const GtObject& o) { return o.frame < 0; });
      }
    }
    std::optional<MovingFilterOptions> moving;
    if (f->gt_moving_kmh) {
      if (!gt) throw Error("--gt-moving-kmh needs ground truth (--gt)");
      moving = MovingFilterOptions{.min_speed_kmh = *f->gt_moving_kmh,
                                   .window_frames = f->gt_moving_window,
                                   .gsd_m_per_px = options.pipeline.pipeline.gsd_m_per_px,
                                   .fps = options.pipeline.pipeline.fps};
      moving->Check();
    }

    RunOutputs outputs;
    outputs.csv_path = f->out;
    outputs.csv_one_based = f->one_based;
    outputs.jsonl_path = f->json;
    outputs.video_path = f->video;
    outputs.homographies_path = f->write_homographies;
    outputs.tracks_path = f->tracks;
    outputs.tracks_only = f->tracks_only;
    outputs.dump_motion_dir = f->dump_motion;
    outputs.dump_stacks_dir = f->dump_stacks;
    outputs.dump_frames = {f->dump_frames.begin(), f->dump_frames.end()};
    outputs.ground_truth = gt ? &*gt : nullptr;
    outputs.progress = !f->no_progress;
    outputs.keep_detections = gt.has_value();
    outputs.keep_homographies = moving.has_value();

    if (!f->summary_json.empty()) CheckWritableOutputPath(f->summary_json);
    InstallStopSignalHandlers();
    const PipelineRunSummary summary = RunPipeline(options.pipeline, source.get(), outputs);
    for (const std::string& line : InputProblemLines(summary, f->input)) LogWarning("{}", line);
    if (!f->summary_json.empty()) {
      WriteFileAtomically(f->summary_json,
                          FormatRunSummaryJson(options.pipeline, summary, f->input));
    }
    if (summary.interrupted)
      LogWarning("interrupted after {} frames; outputs hold every finished frame", summary.frames);
    std::fputs(FormatRunSummary(options.pipeline, summary).c_str(), stdout);
    if (moving) {
      const MovingFilterResult marked =
          MarkStationaryDoNotCare(summary.homographies, *moving, &*gt);
      std::printf("%s\n", FormatMovingFilterLine(*moving, marked).c_str());
    }
    if (gt) {
      std::fputs(FormatMetricsTable(options.evaluation, *gt, {{"aerostack", &summary}}).c_str(),
                 stdout);
      std::printf("ground truth: %s\n", gt_path.c_str());
    }
    if (options.pipeline.tracking.tracker != TrackerKind::kOff) {
      std::printf("tracks: %lld confirmed (%s)\n", summary.tracks,
                  std::string(ToString(options.pipeline.tracking.tracker)).c_str());
    }
    for (const auto& p : {f->out, f->json, f->video, f->write_homographies, f->tracks,
                          f->summary_json}) {
      if (!p.empty()) std::printf("wrote %s\n", p.c_str());
    }
    return summary.interrupted ? 130 : 0;
  };
}

const CommandRegistrar kRegistrar{"detect", "Detect moving vehicles in a video or image folder",
                                  SetUp};

}  // namespace
}  // namespace aerostack::cli
