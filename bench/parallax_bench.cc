// False boxes from parallax: simulated flights past buildings that stand up
// from the ground (SimulationPreset::kOblique: 12-40 m tall, camera tilted 35
// degrees, 1000 px focal length), run through the pipeline frame by frame.
// A false alarm (a box the detection metrics leave unmatched and not
// excused by a do-not-care object) whose centre lies inside a building's
// outline in that frame (SimulatedFrame::structures) counts as a parallax
// false box. Prints per clip and method P, R, f, boxes, false alarms and
// parallax false boxes per frame, the median over frames of the estimated
// homography's worst corner error against the ground's (px), then the
// totals over the seeds.
//
// Usage: parallax_bench [--presets oblique] [--seeds 1,2,3] [--frames 200]
//                       [--size 1280x720] [--gsd 0.15]
//                       [--methods segmentation,detector] [--stacking median]
//                       [--set SECTION.KEY=VALUE ...]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/geometry/homography.h"
#include "aerostack/io/config.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/pipeline/pipeline.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/options.h"
#include "aerostack/util/timer.h"
#include "report_errors.h"

namespace aerostack {
namespace {

// The detection metrics plus what they do not count.
struct Counts {
  EvaluationAccumulator metrics;
  long long boxes = 0, parallax_fp = 0;
  void Merge(const Counts& other) {
    metrics.Merge(other.metrics);
    boxes += other.boxes;
    parallax_fp += other.parallax_fp;
  }
};

// "| P | R | f | boxes/frame | false/frame | parallax false/frame" cells.
std::string Cells(const Counts& c) {
  const EvaluationResult r = c.metrics.Result(ModpConvention::kF4de);
  const double n = static_cast<double>(std::max<long long>(r.frames, 1));
  char text[160];
  std::snprintf(text, sizeof text, "%.3f | %.3f | %.3f | %.2f | %.2f | %.2f", r.precision, r.recall,
                r.f_score, c.boxes / n, r.fp / n, c.parallax_fp / n);
  return text;
}

bool InsideAny(const cv::Point2d& p, const std::vector<std::vector<cv::Point2d>>& polygons) {
  for (const auto& poly : polygons) {
    std::vector<cv::Point2f> contour(poly.begin(), poly.end());
    if (cv::pointPolygonTest(contour, cv::Point2f(p), false) >= 0) return true;
  }
  return false;
}

int Run(int argc, char** argv) {
  CLI::App app("False boxes from parallax on simulated flights past tall buildings");
  std::vector<std::string> presets = {"oblique"};
  std::vector<int> seeds = {1, 2, 3};
  std::vector<std::string> methods = {"segmentation", "detector"};
  std::vector<std::string> assignments;
  std::string size = "1280x720", stacking = "median";
  int frames = 200;
  double gsd = 0.15;
  app.add_option("--presets", presets, "simulator presets")->delimiter(',');
  app.add_option("--seeds", seeds, "simulator seeds")->delimiter(',');
  app.add_option("--frames", frames, "frames per clip");
  app.add_option("--size", size, "frame size WIDTHxHEIGHT");
  app.add_option("--gsd", gsd, "ground sampling distance of the clips, m/px");
  app.add_option("--methods", methods, "detection methods")->delimiter(',');
  app.add_option("--stacking", stacking, "off|mean|median");
  app.add_option("--set", assignments, "pipeline option SECTION.KEY=VALUE (repeatable)");
  CLI11_PARSE(app, argc, argv);
  int width = 0, height = 0;
  if (!ParseFrameSize(size, &width, &height)) {
    std::fprintf(stderr, "error: --size %s: expected WIDTHxHEIGHT\n", size.c_str());
    return 2;
  }
  std::string set_text;
  for (const auto& a : assignments) set_text += " --set " + a;
  std::printf("parallax_bench --frames %d --size %s --gsd %.3f --stacking %s%s\n\n", frames,
              size.c_str(), gsd, stacking.c_str(), set_text.c_str());
  std::printf(
      "| preset | seed | method | P | R | f | boxes/frame | false/frame | parallax false/frame "
      "| H error px | ms/frame |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::map<std::string, Counts> pooled;
  for (const std::string& preset : presets) {
    for (int seed : seeds) {
      SimulationOptions sim;
      sim.preset = preset;
      sim.seed = seed;
      sim.width = width;
      sim.height = height;
      sim.frames = frames;
      sim.gsd_m_per_px = gsd;
      std::vector<cv::Mat> images;
      std::vector<std::vector<GtObject>> moving;
      std::vector<std::vector<std::vector<cv::Point2d>>> structures;
      std::vector<Homography> H_true;
      {
        Simulator simulator(sim);
        SimulatedFrame f;
        while (simulator.Next(&f)) {
          images.push_back(f.image.clone());
          moving.emplace_back();
          for (const SimulatedObject& o : f.objects)
            if (o.moving) moving.back().push_back(o.gt);
          structures.push_back(f.structures);
          H_true.push_back(f.H_curr_from_prev);
        }
      }
      for (const std::string& method : methods) {
        PipelineConfig config;
        const std::vector<std::unique_ptr<OptionSet>> owned = BindOptionSets(&config);
        std::vector<OptionSet*> sets;
        for (auto& s : owned) sets.push_back(s.get());
        ApplyAssignment("pipeline.method=" + method, sets);
        ApplyAssignment("pipeline.stacking=" + stacking, sets);
        ApplyAssignment("pipeline.gsd_m_per_px=" + std::to_string(gsd), sets);
        ApplyAssignment("pipeline.fps=" + std::to_string(sim.fps), sets);
        for (const auto& a : assignments) ApplyAssignment(a, sets);
        config.Check();
        Pipeline pipeline(config);
        FrameResult result;
        const EvaluationOptions eval;
        Counts c;
        std::vector<double> h_err;
        Stopwatch watch;
        for (size_t t = 0; t < images.size(); ++t) {
          pipeline.Process(images[t], &result);
          if (t > 0 && result.motion.registered) {
            // Ground-plane registration error: worst image corner, px.
            const auto a = MappedCorners(result.motion.H_curr_from_prev, width, height);
            const auto b = MappedCorners(H_true[t], width, height);
            double worst = 0;
            for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, cv::norm(a[i] - b[i]));
            h_err.push_back(worst);
          }
          std::vector<Box> boxes;
          for (const Detection& d : result.detections) boxes.push_back(d.box);
          const FrameMatch m = MatchFrame(eval, static_cast<int>(t), moving[t], boxes);
          c.metrics.Add(m);
          c.boxes += static_cast<long long>(boxes.size());
          for (int i : m.false_positives) {
            const Box& b = boxes[i];
            if (InsideAny(b.center(), structures[t])) ++c.parallax_fp;
          }
        }
        const double ms = watch.ElapsedMs() / std::max<size_t>(images.size(), 1);
        std::sort(h_err.begin(), h_err.end());
        const double h_median = h_err.empty() ? 0.0 : h_err[h_err.size() / 2];
        std::printf("| %s | %d | %s | %s | %.2f | %.1f |\n", preset.c_str(), seed, method.c_str(),
                    Cells(c).c_str(), h_median, ms);
        std::fflush(stdout);
        pooled[preset + " " + method].Merge(c);
      }
    }
  }
  std::printf(
      "\n| preset, method (all seeds) | P | R | f | boxes/frame | false/frame | "
      "parallax false/frame |\n|---|---|---|---|---|---|---|\n");
  for (const auto& [name, c] : pooled) std::printf("| %s | %s |\n", name.c_str(), Cells(c).c_str());
  return 0;
}

}  // namespace
}  // namespace aerostack

int main(int argc, char** argv) {
  return aerostack::RunReportingErrors(aerostack::Run, argc, argv);
}
