#include "aerostack/simulation/sequence_writer.h"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aerostack/io/config.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/io/homography_io.h"
#include "aerostack/util/atomic_file.h"
#include "aerostack/util/error.h"
#include "aerostack/util/progress.h"
#include "aerostack/util/stop_signal.h"
#include "aerostack/util/timer.h"

namespace aerostack {

std::string FormatSimulationConfig(const SimulationOptions& options) {
  SimulationOptions copy = options;
  OptionSet set(SimulationOptions::kSection);
  copy.DescribeFields(&set);
  return FormatConfig({&set});
}

cv::Mat DrawGroundTruth(const SimulatedFrame& frame) {
  cv::Mat out;
  cv::cvtColor(frame.image, out, cv::COLOR_GRAY2BGR);
  for (const SimulatedObject& obj : frame.objects) {
    const cv::Scalar colour = !obj.gt.consider ? cv::Scalar(0, 230, 255)
                              : obj.moving     ? cv::Scalar(0, 220, 0)
                                               : cv::Scalar(255, 120, 0);
    const Box& b = obj.gt.box;
    cv::rectangle(out,
                  cv::Rect(static_cast<int>(b.x) - 1, static_cast<int>(b.y) - 1,
                           static_cast<int>(b.w) + 2, static_cast<int>(b.h) + 2),
                  colour, 1);
  }
  return out;
}

namespace {

// Deletes the frames NNNNNN.png numbered `first` and up that an earlier, longer
// sequence left in `frames_dir`, so the folder reads as the sequence just
// written. Other files are left alone.
void RemoveFramesFrom(const std::filesystem::path& frames_dir, int first) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(frames_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() != 10 || name.compare(6, 4, ".png") != 0 ||
        !std::all_of(name.begin(), name.begin() + 6, [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    if (std::stoi(name.substr(0, 6)) < first) continue;
    fs::remove(e.path(), ec);
    if (ec)
      throw Error(fmt::format("cannot remove stale frame {}: {}", e.path().string(), ec.message()));
  }
  if (ec) throw Error(fmt::format("cannot list {}: {}", frames_dir.string(), ec.message()));
}

}  // namespace

SimulationWriteSummary WriteSimulation(const SimulationOptions& options, const std::string& out_dir,
                                       const SimulationWriteOptions& write_options) {
  namespace fs = std::filesystem;
  options.Check();
  if (!write_options.preview_path.empty() &&
      (write_options.preview_frame < 0 || write_options.preview_frame >= options.frames))
    throw Error(fmt::format("preview frame {} is outside 0..{}", write_options.preview_frame,
                            options.frames - 1));
  if (write_options.png_compression < 0 || write_options.png_compression > 9)
    throw Error(fmt::format("png compression {} is outside 0..9", write_options.png_compression));
  std::error_code ec;
  const fs::path dir(out_dir);
  fs::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("cannot create output folder {}: {}", out_dir, ec.message()));
  const fs::path frames_dir = dir / "frames";
  if (write_options.write_frames) {
    fs::create_directories(frames_dir, ec);
    if (ec) throw Error(fmt::format("cannot create {}: {}", frames_dir.string(), ec.message()));
  }
  // scene.toml is the folder's seal: it goes first and comes back last, with
  // the frame count that was written, so a folder whose writing was killed
  // or failed never passes for a complete sequence of these options (the
  // experiment runner reuses a folder whose scene.toml matches).
  const fs::path scene_path = dir / "scene.toml";
  fs::remove(scene_path, ec);
  if (ec) throw Error(fmt::format("cannot replace {}: {}", scene_path.string(), ec.message()));
  AtomicOutputFile gt_moving((dir / "gt_moving.txt").string());
  AtomicOutputFile gt_static((dir / "gt_static.txt").string());
  AtomicOutputFile homographies((dir / "homographies.txt").string());

  cv::VideoWriter video;
  if (!write_options.video_path.empty()) {
    const std::string ext = fs::path(write_options.video_path).extension().string();
    const cv::Size size(options.width, options.height);
    if (ext == ".avi") {
      video.open(write_options.video_path, cv::CAP_FFMPEG,
                 cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), options.fps, size, false);
    } else {  // H.264 where FFmpeg has an encoder, else MPEG-4 part 2
      video.open(write_options.video_path, cv::CAP_FFMPEG,
                 cv::VideoWriter::fourcc('a', 'v', 'c', '1'), options.fps, size, false);
      if (!video.isOpened())
        video.open(write_options.video_path, cv::CAP_FFMPEG,
                   cv::VideoWriter::fourcc('m', 'p', '4', 'v'), options.fps, size, false);
    }
    if (!video.isOpened())
      throw Error(fmt::format("cannot open video {} for writing", write_options.video_path));
  }

  Stopwatch watch;
  Simulator sim(options);
  ProgressLine progress("frames", options.frames);
  if (!write_options.progress) progress.set_enabled(false);
  SimulationWriteSummary summary;
  SimulatedFrame frame;
  const std::vector<int> png_params{cv::IMWRITE_PNG_COMPRESSION, write_options.png_compression};
  while (sim.Next(&frame)) {
    if (write_options.write_frames) {
      const std::string path = (frames_dir / fmt::format("{:06d}.png", frame.index)).string();
      if (!cv::imwrite(path, frame.image, png_params))
        throw Error(fmt::format("cannot write {}", path));
    }
    if (video.isOpened()) video.write(frame.image);
    if (!write_options.preview_path.empty() && frame.index == write_options.preview_frame &&
        !cv::imwrite(write_options.preview_path, DrawGroundTruth(frame),
                     {cv::IMWRITE_PNG_COMPRESSION, 9}))
      throw Error(fmt::format("cannot write {}", write_options.preview_path));
    for (const SimulatedObject& obj : frame.objects) {
      (obj.moving ? gt_moving : gt_static).Write(FormatMotGroundTruthLine(obj.gt));
      ++(obj.moving ? summary.moving_boxes : summary.static_boxes);
    }
    homographies.Write(FormatHomographyLine(frame.index, frame.H_curr_from_prev));
    gt_moving.Flush();
    gt_static.Flush();
    homographies.Flush();
    ++summary.frames;
    progress.Update(summary.frames);
    if (StopRequested()) {
      summary.stopped = true;
      break;
    }
  }
  progress.Finish();
  if (video.isOpened()) video.release();
  gt_moving.Commit();
  gt_static.Commit();
  homographies.Commit();
  if (write_options.write_frames) RemoveFramesFrom(frames_dir, summary.frames);
  SimulationOptions written = options;
  written.frames = summary.frames;
  WriteFileAtomically(scene_path.string(), FormatSimulationConfig(written));
  summary.seconds = watch.ElapsedMs() / 1000.0;
  return summary;
}

}  // namespace aerostack
