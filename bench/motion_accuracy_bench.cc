// Motion detection accuracy on the simulator (the acceptance figures at
// full length): per preset, the image-corner error of the
// estimated against the exact homography (median, p99, max), unregistered
// frames, motion-cluster recall of moving vehicles (>= 10 km/h, visibility
// >= 0.5, moving >= 5 frames) and by speed band, spurious clusters per
// frame, split and merge rates. Scoring: motion/motion_acceptance.h.
//
// Usage: motion_accuracy_bench [--presets urban,parked] [--frames 400]
//                              [--size 1280x720] [--seed 1]
//                              [--set registration|motion|simulation.key=value ...]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "aerostack/io/config.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/testing/motion_acceptance.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"
#include "report_errors.h"

namespace aerostack {
namespace {

int Main(int argc, char** argv) {
  CLI::App app{"motion detection accuracy on simulated presets"};
  std::string presets = "urban,parked", size = "1280x720";
  int frames = 400, seed = 1;
  std::vector<std::string> assignments;
  app.add_option("--presets", presets, "comma-separated simulator presets");
  app.add_option("--frames", frames, "frames per preset");
  app.add_option("--size", size, "frame size WIDTHxHEIGHT");
  app.add_option("--seed", seed, "simulator seed");
  app.add_option("--set", assignments, "registration|motion|simulation.key=value");
  CLI11_PARSE(app, argc, argv);

  RegistrationOptions reg;
  MotionOptions motion;
  SimulationOptions sim;
  sim.frames = frames;
  sim.seed = seed;
  const auto reg_set = BindOptions(&reg), motion_set = BindOptions(&motion),
             sim_set = BindOptions(&sim);
  for (const std::string& a : assignments) {
    ApplyAssignment(a, {reg_set.get(), motion_set.get(), sim_set.get()});
  }
  int width = 0, height = 0;
  if (!ParseFrameSize(size, &width, &height)) {
    throw Error("--size expects WIDTHxHEIGHT, got '" + size + "'");
  }
  std::printf("command:");
  for (int i = 0; i < argc; ++i) std::printf(" %s", argv[i]);
  std::printf("\n");
  for (const std::string& preset : SplitFields(presets)) {
    sim.preset = preset;
    sim.width = width;
    sim.height = height;
    const testing::MotionScore s = testing::ScoreSimulation(sim, reg, motion);
    s.Print(preset + " " + size);
  }
  return 0;
}

}  // namespace
}  // namespace aerostack

int main(int argc, char** argv) {
  return aerostack::RunReportingErrors(aerostack::Main, argc, argv);
}
