// GSD estimation benchmark (pipeline/gsd_estimate.h): simulated clips of the
// given presets at several ground sampling distances, each estimated from its
// first frames as `aerostack detect` does when no GSD is given. Prints, per
// clip, the true and estimated GSD, the relative error, the boxes measured
// and the time the estimate took, then the worst error per GSD.
//
// Usage: gsd_bench [--gsds 0.05,0.15,0.3,0.5] [--presets urban,calm]
//                  [--seeds 1,2,3] [--size 1280x720] [--frames 60]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "aerostack/pipeline/gsd_estimate.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/timer.h"
#include "report_errors.h"

namespace aerostack {
namespace {

int Run(int argc, char** argv) {
  CLI::App app("GSD estimation on simulated clips of known GSD");
  std::vector<double> gsds = {0.05, 0.15, 0.3, 0.5};
  std::vector<std::string> presets = {"urban", "calm"};
  std::vector<int> seeds = {1, 2, 3};
  std::string size = "1280x720";
  GsdEstimateOptions options;
  app.add_option("--gsds", gsds, "true GSDs, m/px")->delimiter(',');
  app.add_option("--presets", presets, "simulator presets")->delimiter(',');
  app.add_option("--seeds", seeds, "simulator seeds")->delimiter(',');
  app.add_option("--size", size, "frame size WIDTHxHEIGHT");
  app.add_option("--frames", options.frames, "frames the estimate uses");
  bool ladder = false;
  app.add_flag("--ladder", ladder, "print every hypothesis's boxes too");
  CLI11_PARSE(app, argc, argv);
  int width = 0, height = 0;
  if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2) {
    std::fprintf(stderr, "error: --size %s: expected WIDTHxHEIGHT\n", size.c_str());
    return 1;
  }
  std::printf("gsd_bench --size %s --frames %d (hypotheses %.2f..%.2f m/px, x%.2f)\n\n",
              size.c_str(), options.frames, options.min_gsd_m_per_px, options.max_gsd_m_per_px,
              options.ratio);
  std::printf("| preset | seed | true m/px | estimate m/px | error | detections | evidence | s |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::map<double, double> worst;
  for (double gsd : gsds) {
    for (const std::string& preset : presets) {
      for (int seed : seeds) {
        SimulationOptions sim;
        sim.preset = preset;
        sim.seed = seed;
        sim.width = width;
        sim.height = height;
        sim.frames = options.frames;
        sim.gsd_m_per_px = gsd;
        sim.block_size_m = std::max(60.0, 130 * gsd / 0.3);
        const std::vector<cv::Mat> frames = RenderClip(sim).frames;
        PipelineConfig config;
        config.pipeline.fps = sim.fps;
        config.pipeline.threads = 1;
        Stopwatch watch;
        const GsdEstimate e = EstimateGsd(options, config, frames);
        const double seconds = watch.ElapsedMs() / 1000;
        const double error = e.success ? e.gsd_m_per_px / gsd - 1 : -1;
        worst[gsd] = std::max(worst[gsd], std::fabs(error));
        std::printf("| %s | %d | %.3f | %s | %+.1f %% | %d | %.2f | %.1f |\n", preset.c_str(), seed,
                    gsd, e.success ? std::to_string(e.gsd_m_per_px).substr(0, 5).c_str() : "none",
                    100 * error, e.detections, e.evidence, seconds);
        if (ladder) {
          for (const GsdHypothesisResult& h : e.ladder) {
            std::printf("|   hypothesis %.3f | | | | | %d | %.2f | |\n", h.hypothesis_m_per_px,
                        h.detections, h.evidence);
          }
          for (const GsdHypothesisResult& h : e.fine) {
            std::printf("|   fine %.3f | | | | | %d | %.2f | |\n", h.hypothesis_m_per_px,
                        h.detections, h.evidence);
          }
        }
        std::fflush(stdout);
      }
    }
  }
  std::printf("\n| true m/px | worst |error| |\n|---|---|\n");
  for (const auto& [gsd, error] : worst) std::printf("| %.3f | %.1f %% |\n", gsd, 100 * error);
  return 0;
}

}  // namespace
}  // namespace aerostack

int main(int argc, char** argv) {
  return aerostack::RunReportingErrors(aerostack::Run, argc, argv);
}
