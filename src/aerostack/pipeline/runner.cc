#include "aerostack/pipeline/runner.h"

#include <algorithm>
#include <filesystem>

#include <fmt/core.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aerostack/io/homography_io.h"
#include "aerostack/motion/motion_output.h"
#include "aerostack/pipeline/frame_tracker.h"
#include "aerostack/pipeline/read_ahead.h"
#include "aerostack/pipeline/stage_overlap.h"
#include "aerostack/pipeline/working_scale.h"
#include "aerostack/tracking/track_drawing.h"
#include "aerostack/tracking/track_file.h"
#include "aerostack/util/atomic_file.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"
#include "aerostack/util/progress.h"
#include "aerostack/util/stop_signal.h"

namespace aerostack {

namespace fs = std::filesystem;

namespace {

void CheckDirectory(const std::string& dir, const char* what) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw Error(dir + ": cannot create " + what + " directory");
  CheckWritableOutputPath((fs::path(dir) / "probe").string());
}

bool ShouldDump(const RunOutputs& o, int frame) {
  return o.dump_frames.empty() ? frame % 50 == 0 : o.dump_frames.count(frame) != 0;
}

// Fig. 1/5 views of the masters whose stacks served as patches this frame;
// if none did, of the three tallest stacks.
// `gray` and `motion` at the working scale (FrameResult::working_frame).
void DumpStacks(const cv::Mat& gray, const MotionFrame& motion, const FrameResult& result,
                const std::string& dir, StackManager* stacks) {
  if (stacks == nullptr) return;
  std::vector<int> ids;
  for (const auto& p : result.patches)
    if (p.source == "stack") ids.push_back(p.stack_id);
  if (ids.empty()) {
    std::vector<const MasterInfo*> masters;
    for (const auto& m : stacks->masters()) masters.push_back(&m);
    std::sort(masters.begin(), masters.end(), [](const MasterInfo* a, const MasterInfo* b) {
      return a->stack_height != b->stack_height ? a->stack_height > b->stack_height : a->id < b->id;
    });
    for (size_t i = 0; i < masters.size() && i < 3; ++i) ids.push_back(masters[i]->id);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  cv::Mat view;
  for (int id : ids) {
    if (RenderStackView(gray, motion, id, 3, stacks, &view)) {
      cv::imwrite(fmt::format("{}/stack_{:06d}_master{}.png", dir, result.frame, id), view);
    }
  }
}

}  // namespace

void DrawAnnotations(const cv::Mat& gray, const FrameResult& result,
                     const std::vector<GtObject>* ground_truth, cv::Mat* bgr) {
  cv::cvtColor(gray, *bgr, cv::COLOR_GRAY2BGR);
  const auto rect = [](const Box& b) {
    return cv::Rect(cvRound(b.x), cvRound(b.y), cvRound(b.w), cvRound(b.h));
  };
  if (ground_truth != nullptr) {
    for (const auto& g : *ground_truth) {
      cv::rectangle(*bgr, rect(g.box), g.consider ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 140, 255), 1);
    }
  }
  for (const auto& c : result.motion.clusters) cv::rectangle(*bgr, rect(c.box), {255, 255, 0}, 1);
  for (const auto& p : result.patches) {
    if (p.source != "stack") continue;
    const double w = p.size.width, h = p.size.height;
    std::vector<cv::Point> poly;
    for (cv::Point2d q : {cv::Point2d(0, 0), cv::Point2d(w, 0), cv::Point2d(w, h), cv::Point2d(0, h)}) {
      const cv::Point2d x = Apply(p.image_from_patch, q);
      poly.emplace_back(cvRound(x.x), cvRound(x.y));
    }
    cv::polylines(*bgr, poly, true, {255, 0, 255}, 1, cv::LINE_AA);
  }
  for (const auto& d : result.detections) cv::rectangle(*bgr, rect(d.box), {0, 0, 255}, 1);
  cv::putText(*bgr, fmt::format("frame {}", result.frame), {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              {255, 255, 255}, 1, cv::LINE_AA);
}

PipelineRunSummary RunPipeline(const PipelineConfig& config, FrameSource* source,
                       const RunOutputs& outputs) {
  // Fail on unwritable outputs before any frame is processed.
  std::vector<std::unique_ptr<DetectionWriter>> writers;
  if (!outputs.csv_path.empty()) writers.push_back(MakeMotCsvWriter(outputs.csv_path, outputs.csv_one_based));
  if (!outputs.jsonl_path.empty()) writers.push_back(MakeJsonLinesWriter(outputs.jsonl_path));
  std::unique_ptr<AtomicOutputFile> homographies;
  if (!outputs.homographies_path.empty()) {
    homographies = std::make_unique<AtomicOutputFile>(outputs.homographies_path);
  }
  std::unique_ptr<TrackFileWriter> track_file;
  if (!outputs.tracks_path.empty()) {
    if (config.tracking.tracker == TrackerKind::kOff) {
      throw Error(outputs.tracks_path + ": a tracks file needs tracking (tracking.tracker is off)");
    }
    track_file = std::make_unique<TrackFileWriter>(outputs.tracks_path);
  }
  CheckDirectory(outputs.dump_motion_dir, "--dump-motion");
  CheckDirectory(outputs.dump_stacks_dir, "--dump-stacks");
  cv::VideoWriter video;
  std::string video_partial;
  if (!outputs.video_path.empty()) {
    CheckWritableOutputPath(outputs.video_path);
    const std::string ext = fs::path(outputs.video_path).extension().string();
    // OpenCV picks the container from the extension, so the temp name keeps it.
    video_partial = outputs.video_path + ".partial" + ext;
    const int fourcc = ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                     : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
    const double fps = source->fps() > 0 ? source->fps() : config.pipeline.fps;
    if (!video.open(video_partial, cv::CAP_FFMPEG, fourcc, fps, source->frame_size(), true)) {
      throw Error(outputs.video_path + ": cannot open video writer (use .mp4 or .avi)");
    }
  }

  Pipeline pipeline(config);
  FrameTracker tracker(config, outputs.tracks_only);
  std::vector<TrackSummary> finished;
  PipelineRunSummary summary;
  // Counts the tracks that ended (in `finished`) and writes them.
  const auto record_finished = [&] {
    summary.tracks += static_cast<long long>(finished.size());
    if (track_file) track_file->Write(finished);
  };
  std::map<int, std::vector<GtObject>> gt_by_frame;
  if (outputs.ground_truth != nullptr) gt_by_frame = outputs.ground_truth->ByFrame();

  ProgressLine progress("frames", source->frame_count());
  if (!outputs.progress) progress.set_enabled(false);
  const auto commit_all = [&] {
    if (tracker.enabled()) {
      finished.clear();
      tracker.Finish(&finished);
      record_finished();
    }
    if (track_file) track_file->Commit();
    for (auto& w : writers) w->Commit();
    if (homographies) homographies->Commit();
    if (video.isOpened()) {
      video.release();
      std::error_code ec;
      fs::rename(video_partial, outputs.video_path, ec);
      if (ec) throw Error(outputs.video_path + ": cannot rename from " + video_partial);
    }
  };

  Stopwatch total;
  auto reader = std::make_unique<ReadAhead>(source, 4);
  cv::Mat frame, canvas;
  FrameResult result;
  FrameTimingMonitor timing;
  try {
    StageOverlap stages(&pipeline);
    // Each result carries the input's index (frames that did not decode
    // leave gaps) and timestamp of its frame.
    const StageOverlap::ReadFn read = [&](cv::Mat* next, int* index, double* time_s) {
      Stopwatch wait;
      const bool more = reader->Next(next, index, time_s);
      summary.read_ms += wait.ElapsedMs();
      return more;
    };
    for (;;) {
      if (!stages.Next(read, &frame, &result)) break;
      timing.Add(result.frame, result.time_s);
      summary.last_frame = result.frame;
      if (tracker.enabled()) {
        Stopwatch track_watch;
        finished.clear();
        tracker.Update(&result, &finished);
        if (outputs.tracks_only) {
          std::erase_if(result.detections, [](const Detection& d) { return d.id < 0; });
        }
        summary.stage_ms.Add("tracking", track_watch.ElapsedMs());
        record_finished();
      }
      Stopwatch out;
      for (auto& w : writers) w->WriteFrame(result.frame, result.detections, result.time_s);
      if (homographies) {
        homographies->Write(
            FormatHomographyLine(result.frame, EstimatedHomography(result.motion)));
        homographies->Flush();
      }
      const std::vector<GtObject>* gt = nullptr;
      if (auto it = gt_by_frame.find(result.frame); it != gt_by_frame.end()) gt = &it->second;
      if (video.isOpened()) {
        DrawAnnotations(frame, result, gt, &canvas);
        if (tracker.enabled()) DrawTracks(tracker.Trails(), &canvas);
        video.write(canvas);
      }
      if (!outputs.dump_motion_dir.empty() && ShouldDump(outputs, result.frame)) {
        DrawMotionOverlay(frame, result.motion, &canvas);
        cv::imwrite(fmt::format("{}/motion_{:06d}.png", outputs.dump_motion_dir, result.frame), canvas);
      }
      if (!outputs.dump_stacks_dir.empty() && ShouldDump(outputs, result.frame)) {
        // The stacks live at the working scale; the result's motion is in
        // input pixels.
        MotionFrame working_motion = result.motion;
        if (result.working_frame.size() != frame.size()) {
          ScaleMotion(double(result.working_frame.cols) / frame.cols,
                      double(result.working_frame.rows) / frame.rows, &working_motion);
        }
        DumpStacks(result.working_frame, working_motion, result, outputs.dump_stacks_dir,
                   pipeline.mutable_stacks());
      }
      summary.output_ms += out.ElapsedMs();
      ++summary.frames;
      summary.detections += static_cast<long long>(result.detections.size());
      summary.patches += static_cast<long long>(result.patches.size());
      summary.stacked_patches += result.stacked_patches;
      if (!result.motion.registered && result.frame > 0) ++summary.unregistered_frames;
      if (outputs.keep_detections) {
        summary.frames_out.push_back({result.frame, result.detections, result.time_s});
      }
      if (outputs.keep_homographies) {
        summary.homographies[result.frame] = EstimatedHomography(result.motion);
      }
      progress.Update(summary.frames);
      if (StopRequested()) {
        summary.interrupted = true;
        break;
      }
    }
  } catch (...) {
    progress.Finish();
    commit_all();
    throw;
  }
  progress.Finish();
  commit_all();
  reader.reset();  // the source is idle from here on
  summary.seconds = total.ElapsedMs() / 1000.0;
  summary.fps = summary.seconds > 0 ? summary.frames / summary.seconds : 0;
  summary.stage_ms.Merge(pipeline.stage_times());
  if (!summary.interrupted) summary.truncation_message = source->truncation_message();
  for (const FrameRange& r : source->skipped()) {
    // Reading ran ahead of an interrupted run; skipped frames beyond the
    // last processed one were never reached by it.
    if (r.first <= summary.last_frame) {
      summary.skipped.push_back({r.first, std::min(r.last, summary.last_frame)});
    }
  }
  summary.skipped_frames = CountFrames(summary.skipped);
  summary.timing = timing.Report();
  summary.timestamps_repaired = source->timestamps_repaired();
  summary.decoder_log = source->decoder_log();
  return summary;
}

}  // namespace aerostack
