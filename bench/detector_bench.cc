// Vehicle detector speed (detection/vehicle_detector.h): time per search patch
// and per frame, and windows per second, with 1 thread and all cores, on the
// real drone images rescaled to the model GSD (0.05 -> 0.3 m/px, 107x107 px,
// rotated so the street's vehicles are upright) and on a 1280x720 "frame"
// tiled from them, scanned as one patch.
//
//   build/bench/detector_bench [--drone-dir ../shared/data/drone_vehicles]
//                              [--model models/vehicle_detector.model] [--repeat 3]
#include <fmt/core.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "aerostack/detection/vehicle_detector.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/util/timer.h"
#include "report_errors.h"

namespace fs = std::filesystem;
using namespace aerostack;

namespace {

long long CountWindows(const VehicleDetector& d, cv::Size size) {
  const DetectorModel& m = d.model();
  long long n = 0;
  for (double s : d.options().ParsedScales()) {
    const int cw = static_cast<int>(std::lround(size.width * s)) / m.channels.shrink;
    const int ch = static_cast<int>(std::lround(size.height * s)) / m.channels.shrink;
    const int ww = m.window_width / m.channels.shrink, wh = m.window_height / m.channels.shrink;
    const int st = d.options().stride_cells;
    if (cw >= ww && ch >= wh)
      n += static_cast<long long>((cw - ww) / st + 1) * ((ch - wh) / st + 1);
  }
  return n;
}

// Runs Detect on every patch with `threads` threads; returns ms for all.
double Run(const VehicleDetector& d, const std::vector<SearchPatch>& patches, int threads,
           int repeat, size_t* detections) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    std::vector<std::vector<ScoredBox>> out(patches.size());
    const Stopwatch clock;
    tbb::parallel_for(size_t{0}, patches.size(), [&](size_t i) { d.Detect(patches[i], &out[i]); });
    best = std::min(best, clock.ElapsedMs());
    *detections = 0;
    for (const auto& o : out) *detections += o.size();
  }
  return best;
}

}  // namespace

int Run(int argc, char** argv) {
  CLI::App app("Vehicle detector benchmark");
  std::string drone_dir = "../shared/data/drone_vehicles", model_path;
  int repeat = 3;
  app.add_option("--drone-dir", drone_dir, "YOLO drone data set (images/)");
  app.add_option("--model", model_path, "detector model (default: the shipped model)");
  app.add_option("--repeat", repeat, "repetitions (best time is reported)");
  CLI11_PARSE(app, argc, argv);

  DetectorOptions options;
  options.model_path = model_path;
  const VehicleDetector detector(options);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(drone_dir) / "images")) {
    files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end(), NaturalLess);
  std::vector<SearchPatch> patches;
  for (const std::string& f : files) {
    const cv::Mat full = cv::imread(f, cv::IMREAD_GRAYSCALE);
    if (full.empty()) continue;
    SearchPatch p;
    cv::Mat small;
    cv::resize(full, small, cv::Size(), 0.05 / 0.3, 0.05 / 0.3, cv::INTER_AREA);
    cv::rotate(small, p.image, cv::ROTATE_90_CLOCKWISE);
    patches.push_back(std::move(p));
  }
  if (patches.empty()) {
    std::fprintf(stderr, "no images in %s/images\n", drone_dir.c_str());
    return 1;
  }
  // A 1280x720 frame tiled from the patches, scanned as one patch.
  SearchPatch frame;
  frame.image = cv::Mat(720, 1280, CV_8UC1, cv::Scalar(127));
  {
    const int tw = patches[0].image.cols, th = patches[0].image.rows;
    size_t k = 0;
    for (int y = 0; y + th <= 720; y += th)
      for (int x = 0; x + tw <= 1280; x += tw, ++k)
        patches[k % patches.size()].image.copyTo(frame.image(cv::Rect(x, y, tw, th)));
  }
  const std::vector<SearchPatch> frames(8, frame);

  long long windows = 0;
  for (const auto& p : patches) windows += CountWindows(detector, p.image.size());
  const long long frame_windows = CountWindows(detector, frame.image.size());
  const int cores = tbb::info::default_concurrency();
  std::printf("command: detector_bench --drone-dir %s --repeat %d\n", drone_dir.c_str(), repeat);
  std::printf("model: %d trees, window %dx%d, scales %s, stride %d cell(s), cascade %s\n",
              detector.model().trees.num_trees(), detector.model().window_width,
              detector.model().window_height, options.scales.c_str(), options.stride_cells,
              options.use_cascade ? "on" : "off");
  std::printf("%-28s %8s %12s %12s %14s %10s\n", "input", "threads", "ms total", "ms / item",
              "windows / s", "boxes");
  for (int threads : {1, cores}) {
    size_t boxes = 0;
    const double ms = Run(detector, patches, threads, repeat, &boxes);
    std::printf("%-28s %8d %12.1f %12.3f %14.3g %10zu\n",
                fmt::format("{} patches {}x{}", patches.size(), patches[0].image.cols,
                            patches[0].image.rows)
                    .c_str(),
                threads, ms, ms / patches.size(), windows / (ms / 1000), boxes);
    const double fms = Run(detector, frames, threads, repeat, &boxes);
    std::printf("%-28s %8d %12.1f %12.3f %14.3g %10zu\n", "8 frames 1280x720", threads, fms,
                fms / frames.size(), frames.size() * frame_windows / (fms / 1000), boxes);
  }
  // Soft cascade off: every window is scored by all trees. Detections can
  // differ: a window whose running sum dipped to cascade_threshold is kept.
  DetectorOptions full = options;
  full.use_cascade = false;
  const VehicleDetector no_cascade(full);
  size_t boxes = 0;
  const double ms = Run(no_cascade, patches, 1, repeat, &boxes);
  std::printf(
      "%-28s %8d %12.1f %12.3f %14.3g %10zu   (cascade off)\n",
      fmt::format("{} patches {}x{}", patches.size(), patches[0].image.cols, patches[0].image.rows)
          .c_str(),
      1, ms, ms / patches.size(), windows / (ms / 1000), boxes);
  return 0;
}

int main(int argc, char** argv) { return RunReportingErrors(Run, argc, argv); }
