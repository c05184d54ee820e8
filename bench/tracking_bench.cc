// Cost and accuracy of the tracking stage with many vehicles in view.
// Synthetic flight (fixed seed): `vehicles` 12 x 6 px vehicles at 30-60 km/h
// in both directions on parallel lanes 25 px apart, always `vehicles` in
// view (one leaving is replaced by one entering); a camera flying at 20 m/s
// with a +-4 px wobble; detections = the boxes with 0.5 px centre noise,
// 5 % of them missed and `vehicles`/10 false positives per frame.
// Both trackers run on identical input; prints ms per frame (tracking only)
// and MOTA / IDF1 / HOTA against the synthetic truth.
//   tracking_bench [--frames 1000] [--vehicles 40] [--seed 1]
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <random>

#include "aerostack/evaluation/tracking_metrics.h"
#include "aerostack/tracking/tracker.h"
#include "aerostack/util/timer.h"

int main(int argc, char** argv) {
  using namespace aerostack;
  int frames = 1000, vehicles = 40, seed = 1;
  CLI::App app{"tracking benchmark"};
  app.add_option("--frames", frames, "frames")->capture_default_str();
  app.add_option("--vehicles", vehicles, "vehicles in view")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  const double gsd = 0.3, fps = 25, width = 1280, pi = 3.14159265358979323846;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.5);
  std::uniform_real_distribution<double> unit(0, 1);
  struct Vehicle {
    int id;
    double x, y, vx;  // world px, px/s
  };
  std::vector<Vehicle> in_view;
  int next_id = 0;
  const auto spawn = [&](double cam_x, bool anywhere) {
    const int lane = next_id % std::max(1, vehicles / 2);
    const bool east = lane % 2 == 0;
    const double speed = (30 + 30 * unit(rng)) / 3.6 / gsd;
    const double x = anywhere ? cam_x + width * unit(rng) : (east ? cam_x - 10 : cam_x + width + 10);
    in_view.push_back({next_id++, x, 40.0 + 25 * lane, east ? speed : -speed});
  };
  for (int i = 0; i < vehicles; ++i) spawn(0, true);

  GroundTruth gt;
  std::vector<FrameDetections> input;
  std::vector<Homography> H(frames, Homography::eye());
  const double cam_speed = 20 / gsd;  // px/s
  const auto cam = [&](double t) {
    return cv::Point2d(cam_speed * t + 4 * std::sin(2 * pi * 1.3 * t), 4 * std::cos(2 * pi * 0.9 * t));
  };
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    const cv::Point2d c = cam(t);
    if (f > 0) {
      const cv::Point2d d = cam((f - 1) / fps) - c;
      H[f] = Homography(1, 0, d.x, 0, 1, d.y, 0, 0, 1);
    }
    FrameDetections fd{f, {}};
    for (Vehicle& v : in_view) {
      v.x += v.vx / fps;
      const Box b{v.x - c.x - 6, v.y - c.y - 3, 12, 6};
      gt.objects.push_back({.frame = f, .id = v.id, .box = b});
      if (unit(rng) < 0.05) continue;
      Detection d;
      d.box = {b.x + noise(rng), b.y + noise(rng), 12, 6};
      fd.detections.push_back(d);
    }
    for (int i = 0; i < vehicles / 10; ++i) {
      Detection d;
      d.box = {width * unit(rng), 40 + 25 * (vehicles / 2) * unit(rng), 12, 6};
      fd.detections.push_back(d);
    }
    input.push_back(std::move(fd));
    std::erase_if(in_view, [&](const Vehicle& v) { return v.x - c.x < -20 || v.x - c.x > width + 20; });
    while (static_cast<int>(in_view.size()) < vehicles) spawn(c.x, false);
  }

  std::printf("tracking_bench --frames %d --vehicles %d --seed %d\n", frames, vehicles, seed);
  for (TrackerKind kind : {TrackerKind::kAerostack, TrackerKind::kSort}) {
    TrackingOptions options;
    options.tracker = kind;
    Tracker tracker(options, gsd, fps);
    std::vector<FrameDetections> out = input;
    std::vector<TrackSummary> finished;
    CpuStopwatch watch;
    for (int f = 0; f < frames; ++f) {
      tracker.Update({f, f / fps, f > 0, H[f]}, &out[f].detections, &finished);
    }
    tracker.Finish(&finished);
    const double ms = watch.ElapsedMs();
    const TrackingResult r = EvaluateTracking({}, gt, out, "bench");
    std::printf("  %-9s %.3f ms/frame (CPU)  MOTA %.4f  IDF1 %.4f  HOTA %.4f  IDSW %lld  "
                "tracks %zu (gt %lld)\n",
                std::string(ToString(kind)).c_str(), ms / frames, r.mota, r.idf1, r.hota,
                r.id_switches, finished.size(), r.gt_tracks);
  }
  return 0;
}
