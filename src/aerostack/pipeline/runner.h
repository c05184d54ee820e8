// Runs the pipeline over a frame source: reads ahead on a second thread,
// gives each frame's detections track ids (tracking/tracker.h, unless
// tracking.tracker = off), writes every finished frame to the outputs at
// once (flushed), every finished track to the tracks file, draws the
// annotated video, honours SIGINT/SIGTERM (finishes the frame, commits the
// outputs) and reports progress and per-stage times. Each frame keeps the
// source's index (frames that did not decode leave gaps) and timestamp
// (FrameResult::time_s, JSON t_s); the summary reports skipped frames,
// decoder messages and irregular timing.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "aerostack/geometry/homography.h"
#include "aerostack/io/detections.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/pipeline/pipeline.h"
#include "aerostack/util/timer.h"

namespace aerostack {

struct RunOutputs {
  std::string csv_path;             // MOT CSV ("" = none)
  bool csv_one_based = false;
  std::string jsonl_path;           // JSON Lines ("" = none)
  std::string video_path;           // annotated video ("" = none)
  std::string homographies_path;    // estimated H_curr_from_prev per frame ("" = none)
  std::string tracks_path;          // finished tracks, tracking/track_file.h ("" = none)
  bool tracks_only = false;         // leave detections without track id out of the outputs
  std::string dump_motion_dir;      // Fig. 3 views of `dump_frames`
  std::string dump_stacks_dir;      // Fig. 1/5 views of stacks at `dump_frames`
  std::set<int> dump_frames;        // frames to dump (empty = every 50th)
  const GroundTruth* ground_truth = nullptr;  // drawn into the video if set
  bool progress = true;
  bool keep_detections = true;      // fill PipelineRunSummary::frames
  bool keep_homographies = false;   // fill PipelineRunSummary::homographies
};

struct PipelineRunSummary {
  long long frames = 0;
  double seconds = 0;
  double fps = 0;
  StageTimes stage_ms;              // totals over the run
  double read_ms = 0;               // time the pipeline waited for frames
  double output_ms = 0;
  long long detections = 0;
  long long stacked_patches = 0;
  long long patches = 0;
  long long unregistered_frames = 0;
  long long tracks = 0;             // confirmed tracks (tracking.tracker != off)
  bool interrupted = false;
  std::string truncation_message;   // non-empty if the input ended early
  std::vector<FrameRange> skipped;  // frames that did not decode (index ranges)
  long long skipped_frames = 0;
  int last_frame = -1;              // index of the last processed frame
  FrameTimingReport timing;         // from the processed frames' timestamps
  long long timestamps_repaired = 0;  // see FrameSource::frame_time_s()
  FfmpegLogCounts decoder_log;      // FFmpeg log lines while reading
  std::vector<FrameDetections> frames_out;
  // Frame -> estimated H_curr_from_prev (zeros when unregistered), as in
  // the --write-homographies file.
  std::map<int, Homography> homographies;
};

// Throws aerostack::Error for unwritable outputs before processing starts.
PipelineRunSummary RunPipeline(const PipelineConfig& config, FrameSource* source,
                       const RunOutputs& outputs);

// Draws motion clusters (cyan), patches that came from stacks (magenta,
// oriented), detections (red) and ground truth (green; do-not-care orange).
void DrawAnnotations(const cv::Mat& gray, const FrameResult& result,
                     const std::vector<GtObject>* ground_truth, cv::Mat* bgr);

}  // namespace aerostack
