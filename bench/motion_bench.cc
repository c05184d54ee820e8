// Independent motion detection benchmark (paper Sec. 3.2; METHOD.md items
// 2-3): time per frame of MotionDetector (corners, pyramidal KLT forward
// and backward, homography, motion vectors, clustering) with a per-step
// breakdown, at each frame size, on one thread and on all cores; in the same
// run and on the same frames a plain OpenCV baseline at the same feature
// count (goodFeaturesToTrack + calcOpticalFlowPyrLK 21x21 + findHomography
// RANSAC, fresh buffers every frame as such code is usually written).
//
// Accuracy is reported with the time: the largest image-corner error of the
// estimated homography against the exact one (median and 99th percentile
// over frames), unregistered frames, and the share of (car, frame) pairs
// from frame 8 on in which a motion cluster has >= 3 vectors inside the
// car's box (padded by 2 px), by speed band.
//
// Scene (registration/synthetic_scene.h): the ground is a frame of
// ../shared/data/clif2007/frames (real urban texture) scaled to 1.4x the
// frame size (random texture if the data is absent), seen by a camera
// drifting 1.5 px/frame with a slow rotation and zoom; 30 textured 20x10 px
// cars drive at 0.2-2.2 px/frame (5-60 km/h at 0.3 m/px and 25 Hz).
//
// --clip VIDEO (or an image folder, e.g. one written by `aerostack
// simulate`) times the same detector on that footage's first --frames frames
// instead, one size; its homographies.txt, when it lies beside the frames,
// gives the corner error (car recall needs the synthetic scene).
//
// Usage: motion_bench [--frames 40] [--warmup 5] [--features N] [--clip PATH]
//                     [--sizes 1280x720,1920x1080] [--window 11] [--levels 3]
//                     [--fb-subsample 4] [--threads 1,0] [--baseline 1]
//                     [--set registration|motion.key=value ...]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "aerostack/io/config.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/io/homography_io.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/motion/motion_detector.h"
#include "aerostack/testing/synthetic_scene.h"
#include "aerostack/util/error.h"
#include "aerostack/util/timer.h"

namespace aerostack {
namespace {

using testing::SceneFrame;
using testing::SceneVehicle;
using testing::SyntheticScene;

constexpr double kGsd = 0.3, kFps = 25.0;

cv::Mat Ground(cv::Size size) {
  const std::filesystem::path dir = "../shared/data/clif2007/frames";
  std::vector<std::string> files;
  if (std::filesystem::is_directory(dir)) {
    for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
  }
  if (!files.empty()) {
    cv::Mat img = cv::imread(files.front(), cv::IMREAD_GRAYSCALE);
    if (!img.empty()) {
      std::printf("ground: %s scaled to %dx%d\n", files.front().c_str(), size.width, size.height);
      cv::Mat out;
      cv::resize(img, out, size, 0, 0, cv::INTER_CUBIC);
      return out;
    }
  }
  std::printf("ground: random texture %dx%d (clif2007 frames not found)\n", size.width,
              size.height);
  return SyntheticScene::Texture(size, 3, 2.0);
}

std::vector<SceneVehicle> Cars(cv::Size ground, int count) {
  cv::RNG rng(11);
  std::vector<SceneVehicle> cars;
  for (int i = 0; i < count; ++i) {
    const double speed = 0.2 + 2.0 * i / std::max(1, count - 1);
    const double heading = rng.uniform(0.0, 2 * CV_PI);
    SceneVehicle v;
    v.start_ground = {rng.uniform(0.3, 0.7) * ground.width, rng.uniform(0.3, 0.7) * ground.height};
    v.velocity = speed * cv::Point2d(std::cos(heading), std::sin(heading));
    cars.push_back(v);
  }
  return cars;
}

// The first frames of a video or image folder as grey images, with the exact
// homographies of the homographies.txt beside them (the sidecar folder of
// `aerostack simulate` output, else the video's folder) when there is one.
struct LoadedClip {
  std::vector<SceneFrame> frames;
  bool has_truth = false;  // frames[t].H_curr_from_prev are exact
};

// Throws aerostack::Error when the input does not open or holds no frame.
LoadedClip LoadClip(const std::string& path, int frames) {
  std::unique_ptr<FrameSource> source = FrameSource::Open(path);
  const std::filesystem::path dir =
      source->sidecar_dir().value_or(std::filesystem::path(path).parent_path().string());
  std::map<int, Homography> truth;
  if (std::filesystem::is_regular_file(dir / "homographies.txt")) {
    truth = ReadHomographies((dir / "homographies.txt").string());
  }
  LoadedClip out;
  out.has_truth = !truth.empty();
  cv::Mat gray;
  while (static_cast<int>(out.frames.size()) < frames && source->Read(&gray)) {
    SceneFrame f;
    f.image = gray.clone();
    f.H_curr_from_prev = Homography::eye();
    const int k = static_cast<int>(out.frames.size());
    if (const auto it = truth.find(k); it != truth.end() && k > 0) f.H_curr_from_prev = it->second;
    out.frames.push_back(std::move(f));
  }
  if (out.frames.empty()) throw Error(path + ": no frame decoded");
  return out;
}

double CornerError(const Homography& A, const Homography& B, cv::Size s) {
  const auto a = MappedCorners(A, s.width, s.height);
  const auto b = MappedCorners(B, s.width, s.height);
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, cv::norm(a[i] - b[i]));
  return worst;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

struct Means {
  double n = 0;
  std::vector<std::pair<std::string, double>> sums;
  void Add(const std::string& key, double ms) {
    for (auto& [k, s] : sums)
      if (k == key) {
        s += ms;
        return;
      }
    sums.emplace_back(key, ms);
  }
  void Print(const char* label) const {
    std::printf("  %-34s", label);
    for (const auto& [k, s] : sums) std::printf(" %s %.2f", k.c_str(), s / std::max(1.0, n));
    std::printf("  [ms/frame]\n");
  }
};

// has_truth: frames[t].H_curr_from_prev are exact (the corner error is
// measured against them).
void RunDetector(const std::vector<SceneFrame>& frames, bool has_truth,
                 const RegistrationOptions& reg, const MotionOptions& motion, int threads,
                 int warmup) {
  RegistrationOptions options = reg;
  options.threads = threads;
  if (threads == 0) cv::setNumThreads(-1);
  MotionDetector detector(options, motion, kGsd, kFps);
  Means means;
  std::vector<double> errors;
  int unregistered = 0, vectors = 0, tracked = 0, checked = 0;
  int found[3] = {0, 0, 0}, total[3] = {0, 0, 0};
  MotionFrame out;
  for (size_t t = 0; t < frames.size(); ++t) {
    detector.Process(frames[t].image, &out);
    if (t > 0 && has_truth) {
      if (out.registered) {
        errors.push_back(
            CornerError(out.H_curr_from_prev, frames[t].H_curr_from_prev, frames[t].image.size()));
      } else {
        ++unregistered;
      }
    }
    if (t >= 8) {
      for (size_t k = 0; k < frames[t].vehicle_centres.size(); ++k) {
        const cv::Point2d c = frames[t].vehicle_centres[k];
        if (c.x < 15 || c.y < 15 || c.x > frames[t].image.cols - 15 ||
            c.y > frames[t].image.rows - 15) {
          continue;
        }
        const double kmh = cv::norm(frames[t].vehicle_velocities[k]) * kGsd * kFps * 3.6;
        const int band = kmh < 15 ? 0 : kmh < 30 ? 1 : 2;
        const Box box{c.x - 12, c.y - 12, 24, 24};
        bool hit = false;
        for (const auto& cl : out.clusters) {
          int inside = 0;
          for (int m : cl.members) inside += box.Contains(out.vectors[m].position);
          hit |= inside >= 3;
        }
        ++total[band];
        found[band] += hit;
      }
    }
    if (static_cast<int>(t) < warmup) continue;
    const MotionTimings& tm = detector.timings();
    const RegistrationTimings& r = tm.registration;
    means.n += 1;
    means.Add("(pyramid, within corner_resp)", r.pyramid_ms);
    means.Add("lk_fwd", r.lk_forward_ms);
    means.Add("lk_bwd", r.lk_backward_ms);
    means.Add("(lk_bwd every k-th, within homography)", r.lk_backward_beside_ms);
    means.Add("homography", r.homography_ms);
    means.Add("corner_resp", r.corners.response_ms);
    means.Add("corner_select", r.corners.select_ms);
    means.Add("subpix", r.corners.subpix_ms);
    means.Add("dense_pass", r.dense_ms);
    means.Add("plane", r.plane_test_ms);
    means.Add("bookkeeping", r.bookkeeping_ms);
    means.Add("vectors+clusters", tm.vectors_ms + tm.cluster_ms);
    means.Add("TOTAL", tm.total_ms);
    vectors += static_cast<int>(out.vectors.size());
    tracked += out.tracked_features;
    checked += r.backward_checked;
  }
  char label[64];
  std::snprintf(label, sizeof(label), "aerostack (%d thread%s)", cv::getNumThreads(),
                cv::getNumThreads() == 1 ? "" : "s");
  means.Print(label);
  std::printf(
      "    tracked %.0f/frame, backward-checked %.0f/frame, motion vectors %.0f/frame, H corner "
      "error median %.4f p99 %.4f px, unregistered %d\n",
      tracked / std::max(1.0, means.n), checked / std::max(1.0, means.n),
      vectors / std::max(1.0, means.n), Percentile(errors, 0.5), Percentile(errors, 0.99),
      unregistered);
  std::printf(
      "    car recall (cluster >= 3 vectors in box): 5-15 km/h %d/%d, 15-30 %d/%d, 30-60 %d/%d\n",
      found[0], total[0], found[1], total[1], found[2], total[2]);
}

void RunBaseline(const std::vector<SceneFrame>& frames, int features, int warmup) {
  Means means;
  std::vector<double> errors;
  for (size_t t = 1; t < frames.size(); ++t) {
    const cv::Mat& prev = frames[t - 1].image;
    const cv::Mat& curr = frames[t].image;
    Stopwatch w;
    std::vector<cv::Point2f> p0, p1;
    cv::goodFeaturesToTrack(prev, p0, features, 0.001, 4, cv::noArray(), 3, true, 0.04);
    const double detect = w.ElapsedMs();
    w.Restart();
    std::vector<uchar> status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(prev, curr, p0, p1, status, err, cv::Size(21, 21), 3);
    const double lk = w.ElapsedMs();
    w.Restart();
    std::vector<cv::Point2f> a, b;
    for (size_t i = 0; i < p0.size(); ++i)
      if (status[i]) {
        a.push_back(p0[i]);
        b.push_back(p1[i]);
      }
    cv::Mat H = a.size() >= 4 ? cv::findHomography(a, b, cv::RANSAC, 1.0) : cv::Mat();
    const double hom = w.ElapsedMs();
    if (!H.empty()) {
      Homography Hm;
      for (int i = 0; i < 9; ++i) Hm.val[i] = H.at<double>(i / 3, i % 3);
      errors.push_back(CornerError(Hm, frames[t].H_curr_from_prev, curr.size()));
    }
    if (static_cast<int>(t) < warmup) continue;
    means.n += 1;
    means.Add("goodFeaturesToTrack", detect);
    means.Add("LK_21x21_fwd", lk);
    means.Add("findHomography", hom);
    means.Add("TOTAL", detect + lk + hom);
  }
  char label[64];
  std::snprintf(label, sizeof(label), "OpenCV baseline (%d thread%s)", cv::getNumThreads(),
                cv::getNumThreads() == 1 ? "" : "s");
  means.Print(label);
  std::printf("    H corner error median %.4f p99 %.4f px\n", Percentile(errors, 0.5),
              Percentile(errors, 0.99));
}

}  // namespace
}  // namespace aerostack

int main(int argc, char** argv) {
  using namespace aerostack;
  CLI::App app{"independent motion detection benchmark"};
  int frames = 40, warmup = 5;
  RegistrationOptions reg;
  MotionOptions motion;
  std::vector<std::string> assignments;
  std::string sizes = "1280x720,1920x1080", clip;
  std::string thread_list = "1,0";
  int baseline = 1;
  app.add_option("--frames", frames, "frames per run");
  app.add_option("--warmup", warmup, "untimed frames at the start");
  app.add_option("--features", reg.max_features, "registration.max_features");
  app.add_option("--window", reg.lk_window, "registration.lk_window");
  app.add_option("--levels", reg.lk_levels, "registration.lk_levels");
  app.add_option("--fb-subsample", reg.fb_check_subsample, "registration.fb_check_subsample");
  app.add_option("--threads", thread_list, "comma-separated thread counts (0 = all cores)");
  app.add_option("--baseline", baseline, "also run the plain OpenCV baseline (0/1)");
  app.add_option("--sizes", sizes, "comma-separated WxH list");
  app.add_option("--clip", clip,
                 "time on this video or image folder instead of the synthetic scene (--sizes is "
                 "then ignored)");
  app.add_option("--set", assignments, "registration|motion.key=value (after the options above)");
  CLI11_PARSE(app, argc, argv);
  const auto reg_set = BindOptions(&reg), motion_set = BindOptions(&motion);
  try {
    for (const std::string& a : assignments) ApplyAssignment(a, {reg_set.get(), motion_set.get()});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::printf(
      "motion_bench --frames %d --warmup %d --features %d --window %d --levels %d --fb-subsample "
      "%d --threads %s --baseline %d --sizes %s\n",
      frames, warmup, reg.max_features, reg.lk_window, reg.lk_levels, reg.fb_check_subsample,
      thread_list.c_str(), baseline, sizes.c_str());
  for (const std::string& a : assignments) std::printf("  --set %s\n", a.c_str());
  std::printf("machine: %d cores (cv::getNumberOfCPUs)\n", cv::getNumberOfCPUs());
  // Every thread count of --threads on the same frames.
  const auto run_all = [&](const std::vector<SceneFrame>& frames_in, bool has_truth) {
    std::stringstream threads_in(thread_list);
    std::string t_item;
    while (std::getline(threads_in, t_item, ',')) {
      const int threads = std::atoi(t_item.c_str());
      cv::setNumThreads(threads > 0 ? threads : -1);
      RunDetector(frames_in, has_truth, reg, motion, threads, warmup);
      if (baseline) RunBaseline(frames_in, reg.max_features, warmup);
    }
  };
  if (!clip.empty()) {
    LoadedClip loaded;
    try {
      loaded = LoadClip(clip, frames);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 1;
    }
    const cv::Size size = loaded.frames.front().image.size();
    std::printf("\n%s: %dx%d, %zu frames (%d timed), %d features%s\n", clip.c_str(), size.width,
                size.height, loaded.frames.size(), static_cast<int>(loaded.frames.size()) - warmup,
                reg.max_features,
                loaded.has_truth ? ", corner error against homographies.txt" : "");
    run_all(loaded.frames, loaded.has_truth);
    return 0;
  }
  std::stringstream list(sizes);
  std::string item;
  while (std::getline(list, item, ',')) {
    int w = 0, h = 0;
    if (!ParseFrameSize(item, &w, &h) || w < 64 || h < 64) {
      std::fprintf(stderr, "error: --sizes entry '%s' is not WxH\n", item.c_str());
      return 1;
    }
    const cv::Size size(w, h);
    const cv::Size ground_size(static_cast<int>(w * 1.4), static_cast<int>(h * 1.4));
    SyntheticScene scene(Ground(ground_size), size, {1.5, -0.8}, 0.0005, 1.0002,
                         Cars(ground_size, 30), 2);
    std::vector<testing::SceneFrame> rendered;
    for (int t = 0; t < frames; ++t) rendered.push_back(scene.Render(t));
    std::printf("\n%dx%d, %d frames (%d timed), %d features\n", w, h, frames, frames - warmup,
                reg.max_features);
    run_all(rendered, true);
  }
  return 0;
}
