// Writes a simulated sequence to a folder that is itself a valid aerostack
// input (io/frame_source.h treats a folder with a frames/ subfolder as one):
//
//   DIR/frames/000000.png ...  8-bit grey frames (unless only a video is asked for)
//   DIR/gt_moving.txt          MOT gt lines of moving, at least partly visible vehicles
//   DIR/gt_static.txt          the same for standing vehicles
//   DIR/homographies.txt       one H_curr_from_prev line per frame (io/homography_io.h)
//   DIR/scene.toml             every option used; `--config DIR/scene.toml`
//                              reproduces the run
//
// Frames are 0-based. Text files appear atomically (util/atomic_file.h); a run
// stopped by SIGINT/SIGTERM commits the frames it finished. scene.toml is
// removed first and written last, with the number of frames actually written,
// so a folder whose writing failed or was killed has none, and one that was
// stopped early does not claim the full length. Frames NNNNNN.png that an
// earlier, longer sequence left in DIR/frames/ are deleted.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>

#include "aerostack/simulation/simulator.h"

namespace aerostack {

struct SimulationWriteOptions {
  bool write_frames = true;  // PNG frames under DIR/frames/
  // Video codec by extension: .avi -> MJPG, otherwise H.264 (avc1), or
  // MPEG-4 part 2 (mp4v) where FFmpeg has no H.264 encoder.
  std::string video_path;   // also (or only) write a video here; "" = none
  bool progress = true;     // progress line on stderr (terminals only)
  int png_compression = 1;  // 0-9; 1 keeps writing fast
  // Also save frame `preview_frame` with its ground-truth boxes drawn
  // (DrawGroundTruth) as a colour PNG here; "" = none.
  std::string preview_path;
  int preview_frame = 0;
};

struct SimulationWriteSummary {
  int frames = 0;
  long long moving_boxes = 0;
  long long static_boxes = 0;
  double seconds = 0;
  bool stopped = false;  // interrupted by a stop signal
};

// Throws aerostack::Error for bad options or an unwritable output.
SimulationWriteSummary WriteSimulation(const SimulationOptions& options, const std::string& out_dir,
                                       const SimulationWriteOptions& write_options = {});

// Colour copy of the frame with its ground truth: moving vehicles green,
// standing ones blue, do-not-care (two-wheelers) yellow, 1 px boxes.
cv::Mat DrawGroundTruth(const SimulatedFrame& frame);

// The [simulation] section of scene.toml for `options`.
std::string FormatSimulationConfig(const SimulationOptions& options);

}  // namespace aerostack
