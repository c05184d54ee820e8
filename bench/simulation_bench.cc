// Simulation benchmark: frames per second of Simulator::Next at a
// given size on one core (OpenCV threads off), per preset, with and without
// JPEG compression, plus start-up time and peak memory. fps is wall-clock,
// cpu_fps counts this process's CPU time only (the figure that does not
// depend on other load on a shared machine). Run
//   build/bin/simulation_bench [--size 1280x720] [--frames 200] [--preset all]
// and for the memory check of long runs
//   build/bin/simulation_bench --size 320x240 --frames 45000 --preset urban

#include <CLI/CLI.hpp>
#include <cstdio>
#include <ctime>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "aerostack/simulation/simulator.h"
#include "aerostack/util/timer.h"
#include "peak_rss.h"

namespace {

// CPU seconds of this process (all threads); with --threads 1 this is the
// one-core cost, independent of other load on the machine.
double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace aerostack;
  CLI::App app{"simulation benchmark"};
  std::string size = "1280x720", preset = "all";
  int frames = 200, threads = 1, seed = 1;
  app.add_option("--size", size, "frame size WxH");
  app.add_option("--frames", frames, "frames per run");
  app.add_option("--preset", preset, "a preset or 'all'");
  app.add_option("--threads", threads, "OpenCV threads (1 = one core)");
  app.add_option("--seed", seed, "seed");
  CLI11_PARSE(app, argc, argv);
  int width = 0, height = 0;
  if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2) {
    std::fprintf(stderr, "error: --size \"%s\": expected WxH\n", size.c_str());
    return 1;
  }
  cv::setNumThreads(threads);
  std::vector<std::string> presets;
  if (preset == "all") {
    for (SimulationPreset p : AllSimulationPresets()) presets.emplace_back(ToString(p));
  } else {
    presets.push_back(preset);
  }
  std::printf("command: %s --size %s --frames %d --preset %s --threads %d --seed %d\n", argv[0],
              size.c_str(), frames, preset.c_str(), threads, seed);
  std::printf("%-10s %-6s %9s %9s %9s %10s %10s %10s\n", "preset", "jpeg", "init_s", "fps",
              "cpu_fps", "moving/fr", "static/fr", "peak_MB");
  for (const std::string& name : presets) {
    for (int jpeg : {90, 0}) {
      SimulationOptions o;
      o.preset = name;
      o.width = width;
      o.height = height;
      o.frames = frames;
      o.seed = seed;
      o.jpeg_quality = jpeg;
      try {
        Stopwatch init;
        Simulator sim(o);
        const double init_s = init.ElapsedMs() / 1000;
        SimulatedFrame f;
        long long moving = 0, standing = 0;
        Stopwatch run;
        const double cpu0 = CpuSeconds();
        while (sim.Next(&f))
          for (const auto& obj : f.objects) ++(obj.moving ? moving : standing);
        const double run_s = run.ElapsedMs() / 1000, cpu_s = CpuSeconds() - cpu0;
        std::printf("%-10s %-6d %9.2f %9.1f %9.1f %10.1f %10.1f %10.0f\n", name.c_str(), jpeg,
                    init_s, frames / run_s, frames / cpu_s, double(moving) / frames,
                    double(standing) / frames, bench::PeakRssMb());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
      }
      std::fflush(stdout);
    }
  }
  return 0;
}
