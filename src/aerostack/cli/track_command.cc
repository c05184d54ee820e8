// `aerostack track --det dets.jsonl --homographies H.txt --out tracked.csv`:
// tracks saved detections again (tracking/tracker.h), e.g. with another
// tracker or other tracking options, without running detection. Input: the
// JSON Lines of `detect --json` (boxes, stack ids) and the camera motion of
// `detect --write-homographies` (zero lines = unregistered frames). Frame
// times are the JSON Lines' `t_s` when every line has one (speeds then
// follow the video's timestamps, and a frame missing from the file, e.g.
// one that did not decode, is a time gap as in `detect`); otherwise every
// frame from 0 to the last is stepped, at frame / --fps. --image-size names
// the frames' size, so that boxes cut by the border stay out of the track
// speeds as in `detect`. Writes the MOT CSV with track ids, and with --tracks
// the finished tracks.
#include <algorithm>
#include <cstdio>
#include <map>

#include <fmt/core.h>

#include "aerostack/cli/command_registry.h"
#include "aerostack/cli/pipeline_flags.h"
#include "aerostack/evaluation/detection_files.h"
#include "aerostack/io/homography_io.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/tracking/track_file.h"
#include "aerostack/util/error.h"
#include "aerostack/util/timer.h"

namespace aerostack::cli {
namespace {

struct TrackFlags {
  std::string det, homographies, out, tracks, image_size;
  bool tracks_only = false, one_based = false;
  PipelineFlags pipeline;
};

CommandRun SetUp(CLI::App* sub) {
  auto f = std::make_shared<TrackFlags>();
  sub->add_option("--det", f->det, "detections as JSON Lines (detect --json)")->required();
  sub->add_option("--homographies", f->homographies,
                  "camera motion per frame (detect --write-homographies)")
      ->required();
  sub->add_option("--out", f->out, "tracked detections as MOT CSV")->required();
  sub->add_option("--tracks", f->tracks, "finished tracks as CSV (see detect --tracks)");
  sub->add_option("--image-size", f->image_size,
                  "WIDTHxHEIGHT of the detections' frames: boxes at their border are left out of "
                  "track speeds (default: unknown, every box counts)");
  sub->add_flag("--tracks-only", f->tracks_only,
                "write only detections with a track id, with the tracks' filtered boxes "
                "(tracking.filtered_boxes)");
  sub->add_flag("--one-based", f->one_based, "the detections use 1-based frames; so does --out");
  AddPipelineFlags(sub, &f->pipeline);
  return [f] {
    AllOptions options;
    ApplyPipelineFlags(f->pipeline, &options);
    const TrackingOptions tracking = options.pipeline.tracking.ForOutput(f->tracks_only);
    if (tracking.tracker == TrackerKind::kOff) throw Error("--tracker off: nothing to do");
    cv::Size image_size;
    if (!f->image_size.empty() &&
        !ParseFrameSize(f->image_size, &image_size.width, &image_size.height)) {
      throw Error("--image-size " + f->image_size + ": expected WIDTHxHEIGHT, e.g. 1280x720");
    }
    std::vector<FrameDetections> frames = ReadDetectionsFile(f->det, f->one_based);
    const std::map<int, Homography> H = ReadHomographies(f->homographies);
    const double fps = options.pipeline.pipeline.fps;
    auto writer = MakeMotCsvWriter(f->out, f->one_based);
    std::unique_ptr<TrackFileWriter> track_file;
    if (!f->tracks.empty()) track_file = std::make_unique<TrackFileWriter>(f->tracks);
    Tracker tracker(tracking, options.pipeline.pipeline.gsd_m_per_px, fps);
    std::vector<TrackSummary> finished;
    long long tracks = 0;
    CpuStopwatch watch;
    const int last = frames.empty() ? -1 : frames.back().frame;
    const bool timed =
        !frames.empty() &&
        std::all_of(frames.begin(), frames.end(), [](const auto& fd) { return fd.time_s >= 0; });
    int stepped = 0;
    const auto step = [&](int frame, double time_s, std::vector<Detection>* dets) {
      TrackerFrame tf{frame, time_s, false, Homography::eye(), image_size};
      if (const auto it = H.find(frame); it != H.end() && frame > 0) {
        tf.registered = IsRegistered(it->second);
        if (tf.registered) tf.H_curr_from_prev = it->second;
      }
      finished.clear();
      tracker.Update(tf, dets, &finished);
      if (f->tracks_only) std::erase_if(*dets, [](const Detection& d) { return d.id < 0; });
      writer->WriteFrame(frame, *dets);
      tracks += static_cast<long long>(finished.size());
      if (track_file) track_file->Write(finished);
      ++stepped;
    };
    if (timed) {
      double previous = -1;
      for (FrameDetections& fd : frames) {
        if (fd.time_s <= previous) {
          throw Error(fmt::format("{}: frame {}: t_s {} does not follow the previous frame's {}",
                                  f->det, fd.frame, fd.time_s, previous));
        }
        previous = fd.time_s;
        step(fd.frame, fd.time_s, &fd.detections);
      }
    } else {
      size_t next = 0;
      std::vector<Detection> empty;
      for (int frame = 0; frame <= last; ++frame) {
        std::vector<Detection>* dets = &empty;
        empty.clear();
        if (next < frames.size() && frames[next].frame == frame) dets = &frames[next++].detections;
        step(frame, frame / fps, dets);
      }
    }
    finished.clear();
    tracker.Finish(&finished);
    tracks += static_cast<long long>(finished.size());
    if (track_file) {
      track_file->Write(finished);
      track_file->Commit();
    }
    writer->Commit();
    std::printf("tracked %d frames (%s, %s): %lld confirmed tracks, %.3f ms/frame\n", stepped,
                std::string(ToString(tracking.tracker)).c_str(),
                timed ? "times from t_s" : "times from --fps", tracks,
                stepped > 0 ? watch.ElapsedMs() / stepped : 0.0);
    std::printf("wrote %s\n", f->out.c_str());
    if (!f->tracks.empty()) std::printf("wrote %s\n", f->tracks.c_str());
    return 0;
  };
}

const CommandRegistrar kRegistrar{"track", "Track saved detections (ids, speeds, tracks file)",
                                  SetUp};

}  // namespace
}  // namespace aerostack::cli
