// Stack management benchmark (paper Sec. 4.4 and 5.3; METHOD.md item 6):
// time per frame of StackManager for N stacks of W x L px with circular
// buffer size H, broken into pose update (incl. dropping lost vectors),
// association, layer insertion and stacked image (median / mean), for the
// accumulation image, the circular mean and the circular median (with the
// widest vectors the CPU runs); the same median with 16-byte vectors only,
// the 8-pass bitwise median and the naive std::nth_element median are
// measured in the same run on the same scene for the ratio, and the median
// with streak removal (stacking/streak_filter.h) for its cost. The paper
// reports 48 ms (accumulation) to 850 ms (median) per frame for ~20 stacks.
//
// Scene: a 1280 x 720 textured background (static camera), N textured
// vehicles driving in different directions at 0.5-1.0 px/frame, 15 motion
// vectors each (0.05 px noise) and one motion cluster per vehicle; masters
// are initialised from the true vehicle boxes in frame 0. Every frame, every
// cluster asks for its suitable stacks, so after H_min frames every stack's
// stacked image is computed every frame (the worst case for the median).
// Accuracy is reported with the time: the background variance in the
// stacked image relative to one layer (lower = background blurred away), the
// mean absolute difference between the fast and the naive median (must be 0)
// and the stacks used per frame.
//
// Runs on one thread (cv::setNumThreads(1)); times are thread CPU time
// (robust on a shared machine; cache interference from other processes still
// counts), means over the timed
// frames after `--warmup` frames (the buffer is full from frame H on). The
// naive row times only its last --naive-frames frames (it is slow) but ends on
// the same frame, so all final stacked images can be compared exactly.
//
// Usage: stacking_bench [--stacks 20] [--width 100] [--length 300]
//                       [--height 50] [--warmup 60] [--frames 100]
//                       [--naive-frames 5] [--seed 1]
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "aerostack/stacking/stack_manager.h"
#include "aerostack/stacking/streak_filter.h"
#include "aerostack/stacking/temporal_median.h"
#include "aerostack/testing/motion_frames.h"
#include "aerostack/util/timer.h"
#include "report_errors.h"

namespace aerostack {
namespace {

struct Vehicle {
  cv::Point2d start;
  double heading = 0;
  double speed = 0;
  std::vector<cv::Point2d> body;  // (across, along) offsets of its features
  cv::Point2d Centre(int t) const {
    return start + speed * t * cv::Point2d(std::cos(heading), std::sin(heading));
  }
};

struct Scene {
  cv::Mat background;
  cv::Mat texture;  // upright vehicle texture, 16 x 32
  std::vector<Vehicle> vehicles;

  Scene(int count, unsigned seed) {
    std::mt19937 rng(seed);
    cv::Mat noise(720, 1280, CV_32F);
    cv::theRNG().state = seed;
    cv::randn(noise, 0, 1);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.0);
    cv::Scalar mean, stddev;
    cv::meanStdDev(noise, mean, stddev);
    noise.convertTo(background, CV_8U, 45.0 / stddev[0], 110.0);
    texture.create(32, 16, CV_8UC1);
    for (int v = 0; v < 32; ++v) {
      for (int u = 0; u < 16; ++u) {
        int g = 210;
        if (v >= 6 && v < 10) g = 40;
        if (u < 2 || u >= 14) g = 90;
        if ((u / 4 + v / 4) % 2 == 0 && v >= 12) g -= 60;
        texture.at<uint8_t>(v, u) = static_cast<uint8_t>(g);
      }
    }
    std::uniform_real_distribution<double> jitter(-0.6, 0.6), speed(0.5, 1.0);
    std::uniform_real_distribution<double> bu(-6.0, 6.0), bv(-14.0, 14.0);
    const int cols = static_cast<int>(std::ceil(std::sqrt(count * 16.0 / 9.0)));
    const int rows = (count + cols - 1) / cols;
    const cv::Point2d centre(640, 360);
    for (int i = 0; i < count; ++i) {
      Vehicle v;
      v.start = {(i % cols + 0.5) * 1280.0 / cols, (i / cols + 0.5) * 720.0 / rows};
      const cv::Point2d to_centre = centre - v.start;
      v.heading = std::atan2(to_centre.y, to_centre.x) + jitter(rng);
      v.speed = speed(rng);
      for (int k = 0; k < 15; ++k) v.body.push_back({bu(rng), bv(rng)});
      vehicles.push_back(v);
    }
  }

  void Render(int t, cv::Mat* frame) const {
    background.copyTo(*frame);
    const cv::Mat mask(32, 16, CV_8UC1, cv::Scalar(255));
    cv::Mat warped, warped_mask;
    for (const Vehicle& v : vehicles) {
      // Warp the texture into the vehicle's bounding rectangle only.
      const Affine2 A = ImageFromUprightPatch(v.Centre(t), v.heading, 16, 32);
      const cv::Rect roi = cv::Rect(v.Centre(t) - cv::Point2d(20, 20), cv::Size(40, 40)) &
                           cv::Rect(0, 0, frame->cols, frame->rows);
      if (roi.empty()) continue;
      cv::Matx23d M = OpenCvMapFromBoxConvention(A);  // texture -> image
      M(0, 2) -= roi.x;
      M(1, 2) -= roi.y;
      cv::warpAffine(texture, warped, cv::Mat(M), roi.size(), cv::INTER_LINEAR);
      cv::warpAffine(mask, warped_mask, cv::Mat(M), roi.size(), cv::INTER_NEAREST);
      warped.copyTo((*frame)(roi), warped_mask);
    }
  }

  MotionFrame Motion(int t, std::mt19937* rng) const {
    std::normal_distribution<double> noise(0.0, 0.05);
    MotionFrame f;
    f.frame_index = t;
    f.registered = true;
    for (size_t c = 0; c < vehicles.size(); ++c) {
      const Vehicle& v = vehicles[c];
      const cv::Point2d d(std::cos(v.heading), std::sin(v.heading)), right(-d.y, d.x);
      MotionCluster cluster;
      std::vector<cv::Point2d> points;
      for (size_t k = 0; k < v.body.size(); ++k) {
        MotionVector mv;
        mv.track_id = static_cast<int64_t>(c * 1000 + k);
        mv.position = v.Centre(t) + v.body[k].x * right + v.body[k].y * d +
                      cv::Point2d(noise(*rng), noise(*rng));
        mv.velocity = v.speed * d + cv::Point2d(noise(*rng), noise(*rng));
        mv.direction_rad = std::atan2(mv.velocity.y, mv.velocity.x);
        mv.track_length = t + 1;
        mv.cluster = static_cast<int>(c);
        cluster.members.push_back(static_cast<int>(f.vectors.size()));
        points.push_back(mv.position);
        f.vectors.push_back(mv);
      }
      cluster.velocity = v.speed * d;
      cluster.direction_rad = v.heading;
      testing::SetClusterGeometry(points, v.heading, 8, 3, &cluster);
      f.clusters.push_back(cluster);
    }
    return f;
  }
};

struct Result {
  double pose_ms = 0, association_ms = 0, layer_ms = 0, stacked_ms = 0, total_ms = 0;
  double patches_per_frame = 0;
  double streak_ms = 0;       // streak removal over the whole stacked patches
  double variance_ratio = 0;  // background variance stacked / single layer
  std::vector<cv::Mat> last_stacked;
};

double BackgroundVariance(const cv::Mat& img) {
  // Ring around the vehicle at the stack centre, 20 px wide.
  const int cx = img.cols / 2, cy = img.rows / 2;
  double s = 0, s2 = 0;
  int n = 0;
  for (int v = cy - 40; v < cy + 40; ++v) {
    for (int u = cx - 30; u < cx + 30; ++u) {
      if (std::abs(u - cx) < 12 && std::abs(v - cy) < 22) continue;
      const double g = img.at<uint8_t>(v, u);
      s += g;
      s2 += g * g;
      ++n;
    }
  }
  return s2 / n - (s / n) * (s / n);
}

Result Run(const Scene& scene, StackingOptions options, MedianKernel kernel, int warmup, int frames,
           unsigned seed, int streak_radius_px) {
  StackManager manager(options);
  std::mt19937 rng(seed);
  cv::Mat frame;
  std::vector<SearchPatch> patches;
  Result r;
  std::vector<double> single_variance;
  for (int t = 0; t <= warmup + frames; ++t) {
    scene.Render(t, &frame);
    const MotionFrame motion = scene.Motion(t, &rng);
    if (t == warmup + 1) manager.set_median_kernel(kernel);  // warm-up frames use kAuto
    CpuStopwatch watch;
    manager.Update(frame, motion);
    int used = 0;
    for (size_t c = 0; c < motion.clusters.size(); ++c) {
      manager.SuitablePatches(motion, static_cast<int>(c), &patches);
      used += static_cast<int>(patches.size());
      if (streak_radius_px > 0) {
        CpuStopwatch streak_watch;
        for (SearchPatch& p : patches) {
          cv::Mat flat;
          RemoveStreaks(p.image, p.valid, streak_radius_px, &flat);
          p.image = flat;
        }
        if (t > warmup) r.streak_ms += streak_watch.ElapsedMs();
      }
      if (t == warmup + frames) {
        for (const SearchPatch& p : patches) r.last_stacked.push_back(p.image);
      }
    }
    const double total = watch.ElapsedMs();
    if (t == 0) {
      std::vector<Detection> boxes;
      for (const Vehicle& v : scene.vehicles) {
        Detection d;
        d.box = {v.Centre(0).x - 10, v.Centre(0).y - 16, 20, 32};
        boxes.push_back(d);
      }
      manager.InitializeFromDetections(boxes, motion);
    }
    if (t == 1) {
      for (const MasterInfo& m : manager.masters()) {
        single_variance.push_back(BackgroundVariance(manager.StackedImage(m.id)));
      }
    }
    if (t > warmup) {
      const StackTimings& tm = manager.timings();
      r.pose_ms += tm.drop_ms + tm.pose_ms;
      r.association_ms += tm.association_ms + tm.init_ms;
      r.layer_ms += tm.layer_ms;
      r.stacked_ms += tm.stacked_ms;
      r.total_ms += total;
      r.patches_per_frame += used;
    }
  }
  for (double* x : {&r.pose_ms, &r.association_ms, &r.layer_ms, &r.stacked_ms, &r.total_ms,
                    &r.patches_per_frame, &r.streak_ms}) {
    *x /= std::max(1, frames);
  }
  double ratio = 0;
  size_t n = std::min(single_variance.size(), r.last_stacked.size());
  for (size_t i = 0; i < n; ++i)
    ratio += BackgroundVariance(r.last_stacked[i]) / single_variance[i];
  r.variance_ratio = n ? ratio / n : 0;
  return r;
}

int Main(int argc, char** argv) {
  CLI::App app{"stack management benchmark"};
  int stacks = 20, width = 100, length = 300, height = 50, warmup = 60, frames = 100;
  int naive_frames = 5;
  unsigned seed = 1;
  app.add_option("--stacks", stacks, "number of vehicles / stacks")->check(CLI::Range(1, 200));
  app.add_option("--width", width, "stack width, px")->check(CLI::Range(16, 1000));
  app.add_option("--length", length, "stack length, px")->check(CLI::Range(32, 2000));
  app.add_option("--height", height, "circular buffer size H")->check(CLI::Range(2, 255));
  app.add_option("--warmup", warmup, "frames before timing")->check(CLI::Range(0, 100000));
  app.add_option("--frames", frames, "timed frames")->check(CLI::Range(1, 100000));
  app.add_option("--naive-frames", naive_frames, "timed frames for the naive median")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "scene seed");
  CLI11_PARSE(app, argc, argv);
  cv::setNumThreads(1);

  const Scene scene(stacks, seed);
  StackingOptions options;
  options.area_width_px = width;
  options.area_length_px = length;
  options.height = height;
  options.h_min = std::min(25, height - 1);
  options.max_masters = std::max(100, stacks);
  options.Check();

  std::printf(
      "stacking_bench --stacks %d --width %d --length %d --height %d --warmup %d "
      "--frames %d --naive-frames %d --seed %u\n",
      stacks, width, length, height, warmup, frames, naive_frames, seed);
  std::printf(
      "%d stacks of %dx%d px, H = %d, H_min = %d, one thread, mean CPU ms per frame over "
      "%d frames after %d\n\n",
      stacks, width, length, height, options.h_min, frames, warmup);
  std::printf("%-26s %8s %8s %8s %9s %8s %8s %10s\n", "arrangement", "pose", "assoc", "layers",
              "stacked", "total", "stacks", "bg var");

  struct Row {
    std::string name;
    StackArrangement arrangement;
    MedianKernel kernel;
    int frames;
    int streak_radius_px = 0;  // streak removal on the whole stacked patches (0 = off)
  };
  // Every row ends on the same frame, so the final stacks hold the same layers.
  naive_frames = std::min(naive_frames, frames);
  const std::vector<Row> rows = {
      {"accumulation", StackArrangement::kAccumulation, MedianKernel::kAuto, frames},
      {"mean (circular)", StackArrangement::kCircularMean, MedianKernel::kAuto, frames},
      {std::string("median (circular, ") + ToString(BestSimdWidth()) + ")",
       StackArrangement::kCircularMedian, MedianKernel::kAuto, frames},
      {"median + streak removal", StackArrangement::kCircularMedian, MedianKernel::kAuto, frames,
       40},
      {"median, 16-byte vectors", StackArrangement::kCircularMedian, MedianKernel::kAutoBaseline,
       frames},
      {"median, 8-pass bitwise", StackArrangement::kCircularMedian, MedianKernel::kBitwise, frames},
      {"median, naive nth_element", StackArrangement::kCircularMedian, MedianKernel::kNaive,
       naive_frames},
  };
  std::vector<Result> results;
  for (const Row& row : rows) {
    options.arrangement = row.arrangement;
    results.push_back(Run(scene, options, row.kernel, warmup + frames - row.frames, row.frames,
                          seed, row.streak_radius_px));
    const Result& r = results.back();
    std::printf("%-26s %8.3f %8.3f %8.3f %9.3f %8.3f %8.1f %10.3f\n", row.name.c_str(), r.pose_ms,
                r.association_ms, r.layer_ms, r.stacked_ms, r.total_ms, r.patches_per_frame,
                r.variance_ratio);
    std::fflush(stdout);
  }
  // Exactness: the production median against nth_element on the same final
  // stacks (same scene, same seeds, so the same layers).
  const Result& fast = results[2];
  const Result& streaks = results[3];
  const Result& baseline = results[4];
  const Result& bitwise = results[5];
  const Result& naive = results[6];
  double fast_vs_bitwise = 0;
  for (size_t i = 0; i < std::min(fast.last_stacked.size(), bitwise.last_stacked.size()); ++i) {
    fast_vs_bitwise += cv::norm(fast.last_stacked[i], bitwise.last_stacked[i], cv::NORM_L1);
  }
  std::printf(
      "\nmedian speed-up over naive nth_element (stacked image): %.0fx (one-pass), "
      "%.0fx (one-pass, 16-byte vectors), %.0fx (8-pass)\n",
      naive.stacked_ms / std::max(1e-9, fast.stacked_ms),
      naive.stacked_ms / std::max(1e-9, baseline.stacked_ms),
      naive.stacked_ms / std::max(1e-9, bitwise.stacked_ms));
  std::printf("median total per frame: %.3f ms (target <= 3 ms; paper 850 ms)\n", fast.total_ms);
  std::printf(
      "streak removal (radius 40 px = 12 m at 0.3 m/px) over the whole stacked patches: %.3f ms "
      "per frame (the pipeline filters only the searched ROI part)\n",
      streaks.streak_ms);
  std::printf("sum |one-pass - 8-pass| over the final stacked images: %.0f (must be 0)\n",
              fast_vs_bitwise);
  double naive_vs_fast = 0, baseline_vs_fast = 0;
  for (size_t i = 0; i < std::min(fast.last_stacked.size(), naive.last_stacked.size()); ++i) {
    naive_vs_fast += cv::norm(fast.last_stacked[i], naive.last_stacked[i], cv::NORM_L1);
  }
  for (size_t i = 0; i < std::min(fast.last_stacked.size(), baseline.last_stacked.size()); ++i) {
    baseline_vs_fast += cv::norm(fast.last_stacked[i], baseline.last_stacked[i], cv::NORM_L1);
  }
  std::printf("sum |one-pass - one-pass 16-byte| over the final stacked images: %.0f (must be 0)\n",
              baseline_vs_fast);
  std::printf("sum |one-pass - naive| over the final stacked images: %.0f (must be 0)\n",
              naive_vs_fast);
  std::printf(
      "columns: ms per frame for pose update (incl. dropping lost vectors), k-NN "
      "association, layer insertion (warp into the ring), stacked images of the "
      "used stacks, and the whole Update + SuitablePatches; stacks = stacks used per "
      "frame; bg var = background variance of the stacked image / one layer\n");
  return 0;
}

}  // namespace
}  // namespace aerostack

int main(int argc, char** argv) {
  return aerostack::RunReportingErrors(aerostack::Main, argc, argv);
}
