// Detections and their output formats.
//
// MOTChallenge CSV: frame,id,x,y,w,h,conf,-1,-1,-1 with the track id, or
//   -1 for untracked detections. Frames are 0-based (as everywhere in aerostack) unless the
//   writer is told to write 1-based frames (MOTChallenge's own convention).
// JSON Lines: one object per frame:
//   {"frame":0,"t_s":0.0,"detections":[{"x":..,"y":..,"w":..,"h":..,"score":..,
//     "method":"segmentation","source":"stack","stack_id":3}]}
//   t_s is the frame's time in seconds since frame 0 (from the video's
//   timestamps; rounded to microseconds), left out when not given.
//   A tracked detection adds "id" and, once its track has a velocity,
//   "vx_px","vy_px" (px/frame), "speed_kmh" and "heading_deg".
// Both writers append one frame at a time and flush, so an interrupted run
// keeps every finished frame (see util/atomic_file.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerostack/geometry/box.h"
#include "aerostack/util/atomic_file.h"

namespace aerostack {

struct Detection {
  Box box;              // axis-aligned, image pixels
  double score = 1.0;   // classifier confidence, or 1 for segmentation
  std::string method;   // "segmentation", "detector", "baseline-diff"
  std::string source;   // "roi" (motion ROI) or "stack" (stacked image)
  int stack_id = -1;    // master vector id when source == "stack"
  int id = -1;          // track id; -1 for untracked detections
  // Track state (tracking/tracker.h), when has_motion: motion over the ground
  // in current-image px per frame (camera motion removed), ground speed in
  // km/h and heading in degrees clockwise from image up.
  bool has_motion = false;
  double vx_px = 0, vy_px = 0, speed_kmh = 0, heading_deg = 0;
};

class DetectionWriter {
 public:
  virtual ~DetectionWriter() = default;
  // `time_s` < 0: the frame's time is unknown (the CSV never holds it).
  virtual void WriteFrame(int frame, const std::vector<Detection>& detections,
                          double time_s = -1) = 0;
  virtual void Commit() = 0;
};

std::unique_ptr<DetectionWriter> MakeMotCsvWriter(const std::string& path, bool one_based_frames);
std::unique_ptr<DetectionWriter> MakeJsonLinesWriter(const std::string& path);

struct FrameDetections {
  int frame = 0;
  std::vector<Detection> detections;
  double time_s = -1;  // seconds since frame 0; < 0 = unknown
};

// Reads MOT CSV detections (also accepts MOT gt lines: the 7th column is
// taken as the score). Throws aerostack::Error naming file:line.
std::vector<FrameDetections> ReadMotDetections(const std::string& path, bool one_based_frames);

}  // namespace aerostack
