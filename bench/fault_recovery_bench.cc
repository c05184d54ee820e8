// Degenerate-video benchmark: for every simulator fault
// (simulation/simulator.h) and pipeline method, how the pipeline behaves
// around the fault. Columns:
//   pre      recall over frames [warmup, fault_start)
//   during   recall over the fault's frames ("-" without ground truth)
//   back     frames after the fault's last frame until the recall over a
//            sliding window of --window frames is >= --share x pre
//            ("never" if not within the clip)
//   backR    the same, against the recall of the fault-free clip (same seed)
//            on the same window: >= --share x reference
//   unreg    frames the motion detector marked unregistered, and the range
//   bad      detections with NaN or outside the frame + non-finite H
//   wrongH   registered frames whose H moves an image corner more than 3 px
//            from the exact simulator motion; maxHerr the largest such
//            corner error (px) over the registered frames
//   ms/frame pipeline wall time per frame
// The unit test pipeline/fault_recovery_test asserts generous floors on the
// same quantities.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/pipeline/pipeline.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/timer.h"
#include "report_errors.h"

namespace aerostack {
namespace {

struct Settings {
  std::string preset = "calm";
  int width = 640, height = 360;
  int frames = 130;
  int fault_start = 60;
  int fault_frames = 5;
  int seed = 3;
  int warmup = 20;
  int window = 10;
  double share = 0.8;
  int threads = 1;
  bool per_frame = false;
};

SimulatedClip Simulate(const Settings& s, const std::string& fault) {
  SimulationOptions options;
  options.preset = s.preset;
  options.width = s.width;
  options.height = s.height;
  options.frames = s.frames;
  options.seed = s.seed;
  options.fault = fault;
  options.fault_start = s.fault_start;
  options.fault_frames = s.fault_frames;
  return RenderClip(options);
}

struct Row {
  std::vector<int> tp, num_gt, num_det;
  std::vector<bool> registered;
  int unregistered = 0, first_unreg = -1, last_unreg = -1;
  int bad = 0, wrong_h = 0;
  double worst_h_px = 0;
  double ms_per_frame = 0;
  std::string error;
};

Row Run(const Settings& s, const PipelineConfig& config, const SimulatedClip& clip) {
  Row row;
  try {
    Pipeline pipeline(config);
    FrameResult result;
    const EvaluationOptions eval;
    Stopwatch watch;
    double pipeline_ms = 0;
    for (size_t t = 0; t < clip.frames.size(); ++t) {
      watch.Restart();
      pipeline.Process(clip.frames[t], &result);
      pipeline_ms += watch.ElapsedMs();
      const MotionFrame& m = result.motion;
      if (!IsFinite(m.H_curr_from_prev)) ++row.bad;
      if (!m.registered && t > 0) {
        ++row.unregistered;
        if (row.first_unreg < 0) row.first_unreg = static_cast<int>(t);
        row.last_unreg = static_cast<int>(t);
      }
      if (m.registered && t > 0 && IsFinite(m.H_curr_from_prev)) {
        const auto a = MappedCorners(m.H_curr_from_prev, s.width, s.height);
        const auto b = MappedCorners(clip.H_true[t], s.width, s.height);
        double worst = 0;
        for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, cv::norm(a[i] - b[i]));
        if (!(worst <= 3.0)) ++row.wrong_h;
        if (!(worst <= row.worst_h_px)) row.worst_h_px = worst;
      }
      std::vector<Box> boxes;
      for (const Detection& d : result.detections) {
        const Box& b = d.box;
        const bool ok = std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.w) &&
                        std::isfinite(b.h) && b.x >= 0 && b.y >= 0 && b.w > 0 && b.h > 0 &&
                        b.right() <= s.width && b.bottom() <= s.height;
        if (!ok) ++row.bad;
        boxes.push_back(b);
      }
      const FrameMatch fm = MatchFrame(eval, static_cast<int>(t), clip.moving[t], boxes);
      row.tp.push_back(fm.tp());
      row.num_gt.push_back(fm.num_gt);
      row.num_det.push_back(fm.num_det);
      row.registered.push_back(m.registered);
    }
    row.ms_per_frame = pipeline_ms / std::max<size_t>(clip.frames.size(), 1);
  } catch (const std::exception& e) {
    row.error = e.what();
  }
  return row;
}

double RecallOver(const Row& r, int begin, int end, bool* has_gt = nullptr) {
  long long tp = 0, gt = 0;
  for (int t = begin; t < end && t < static_cast<int>(r.tp.size()); ++t) {
    tp += r.tp[t];
    gt += r.num_gt[t];
  }
  if (has_gt) *has_gt = gt > 0;
  return gt > 0 ? static_cast<double>(tp) / gt : 1.0;
}

int Run(int argc, char** argv) {
  Settings s;
  std::string size = "640x360";
  std::vector<std::string> faults = {"black",   "uniform", "cut",           "frozen",
                                     "dropped", "blur",    "fast_rotation", "zoom"};
  CLI::App app{"fault_recovery_bench: pipeline behaviour around injected simulator faults"};
  app.add_option("--preset", s.preset, "simulator preset");
  app.add_option("--size", size, "WxH");
  app.add_option("--frames", s.frames, "frames per clip");
  app.add_option("--fault-start", s.fault_start, "first faulty frame");
  app.add_option("--fault-frames", s.fault_frames, "faulty frames (ignored by cut)");
  app.add_option("--seed", s.seed, "simulator seed");
  app.add_option("--warmup", s.warmup, "frames before the pre-fault recall is measured");
  app.add_option("--window", s.window, "sliding recall window, frames");
  app.add_option("--share", s.share, "recovered = window recall >= share x pre-fault recall");
  app.add_option("--threads", s.threads, "pipeline threads");
  app.add_option("--faults", faults, "faults to run");
  app.add_flag("--per-frame", s.per_frame, "also print tp/gt/detections/registered per frame");
  CLI11_PARSE(app, argc, argv);
  if (!ParseFrameSize(size, &s.width, &s.height)) {
    std::fprintf(stderr, "--size must be WxH\n");
    return 2;
  }

  std::printf(
      "# fault_recovery_bench --preset %s --size %dx%d --frames %d --fault-start %d "
      "--fault-frames %d --seed %d --window %d --share %.2f --threads %d\n",
      s.preset.c_str(), s.width, s.height, s.frames, s.fault_start, s.fault_frames, s.seed,
      s.window, s.share, s.threads);
  std::printf("%-14s %-20s %5s %6s %5s %5s %5s %-8s %4s %6s %7s %8s\n", "fault", "method", "pre",
              "during", "back", "backR", "unreg", "range", "bad", "wrongH", "maxHerr", "ms/frame");
  struct Method {
    const char* name;
    DetectionMethod method;
    StackingMode stacking;
  };
  const Method methods[] = {
      {"segmentation+median", DetectionMethod::kSegmentation, StackingMode::kMedian},
      {"segmentation+off", DetectionMethod::kSegmentation, StackingMode::kOff},
      {"detector+median", DetectionMethod::kDetector, StackingMode::kMedian}};
  // The same clip without a fault: after the fault the scene (vehicles
  // entering, leaving) differs from the pre-fault frames, so recovery is
  // also measured against this run's recall on the same frames ("backR").
  const SimulatedClip reference_clip = Simulate(s, "none");
  std::vector<Row> reference;
  for (const Method& m : methods) {
    PipelineConfig config;
    config.pipeline.method = m.method;
    config.pipeline.stacking = m.stacking;
    config.pipeline.threads = s.threads;
    reference.push_back(Run(s, config, reference_clip));
  }
  for (const std::string& fault : faults) {
    const SimulatedClip clip = Simulate(s, fault);
    const int fault_end = fault == "cut" ? s.fault_start + 1 : s.fault_start + s.fault_frames;
    for (size_t mi = 0; mi < std::size(methods); ++mi) {
      const Method& m = methods[mi];
      const Row& ref = reference[mi];
      PipelineConfig config;
      config.pipeline.method = m.method;
      config.pipeline.stacking = m.stacking;
      config.pipeline.threads = s.threads;
      const Row r = Run(s, config, clip);
      if (!r.error.empty()) {
        std::printf("%-14s %-22s EXCEPTION: %s\n", fault.c_str(), m.name, r.error.c_str());
        continue;
      }
      const double pre = RecallOver(r, s.warmup, s.fault_start);
      bool during_has_gt = false;
      const double during = RecallOver(r, s.fault_start, fault_end, &during_has_gt);
      int back = -1;
      for (int t = fault_end; t + s.window <= static_cast<int>(r.tp.size()); ++t) {
        if (RecallOver(r, t, t + s.window) >= s.share * pre) {
          back = t - fault_end;
          break;
        }
      }
      int back_ref = -1;
      for (int t = fault_end; ref.error.empty() && t + s.window <= static_cast<int>(r.tp.size());
           ++t) {
        if (RecallOver(r, t, t + s.window) >= s.share * RecallOver(ref, t, t + s.window)) {
          back_ref = t - fault_end;
          break;
        }
      }
      char during_text[16], back_text[16], back_ref_text[16], range[24];
      std::snprintf(back_ref_text, sizeof back_ref_text, back_ref >= 0 ? "%d" : "never", back_ref);
      std::snprintf(during_text, sizeof during_text, during_has_gt ? "%.2f" : "-", during);
      std::snprintf(back_text, sizeof back_text, back >= 0 ? "%d" : "never", back);
      if (r.unregistered > 0)
        std::snprintf(range, sizeof range, "%d-%d", r.first_unreg, r.last_unreg);
      else
        std::snprintf(range, sizeof range, "-");
      std::printf("%-14s %-20s %5.2f %6s %5s %5s %5d %-8s %4d %6d %7.1f %8.1f\n", fault.c_str(),
                  m.name, pre, during_text, back_text, back_ref_text, r.unregistered, range, r.bad,
                  r.wrong_h, r.worst_h_px, r.ms_per_frame);
      if (s.per_frame) {
        std::printf("  frame:tp/gt/det[u=unregistered]");
        for (size_t t = 0; t < r.tp.size(); ++t)
          std::printf(" %zu:%d/%d/%d%s", t, r.tp[t], r.num_gt[t], r.num_det[t],
                      r.registered[t] ? "" : "u");
        std::printf("\n");
      }
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace
}  // namespace aerostack

int main(int argc, char** argv) {
  return aerostack::RunReportingErrors(aerostack::Run, argc, argv);
}
