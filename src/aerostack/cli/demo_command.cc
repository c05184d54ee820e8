// `aerostack demo`: the README's main job on a built-in input. Simulates a
// short `urban` clip with exact ground truth, runs the pipeline with
// stacking off and on (and the frame-differencing baseline) on the same
// frames, prints the metric rows side by side and says where it wrote the
// annotated video and the stack images.
#include <cstdio>
#include <filesystem>

#include <fmt/core.h>

#include "aerostack/cli/command_registry.h"
#include "aerostack/cli/pipeline_flags.h"
#include "aerostack/cli/run_report.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/pipeline/runner.h"
#include "aerostack/simulation/sequence_writer.h"
#include "aerostack/util/error.h"
#include "aerostack/util/stop_signal.h"

namespace aerostack::cli {
namespace {

namespace fs = std::filesystem;

struct DemoFlags {
  std::string out = "demo_output";
  std::string preset = "urban";
  std::string size = "1280x720";
  int frames = 200;
  int seed = 1;
  PipelineFlags pipeline;
};

CommandRun SetUp(CLI::App* sub) {
  auto f = std::make_shared<DemoFlags>();
  sub->add_option("--out", f->out, "output folder")->capture_default_str();
  sub->add_option("--preset", f->preset, "simulator preset")->capture_default_str();
  sub->add_option("--size", f->size, "frame size WIDTHxHEIGHT")->capture_default_str();
  sub->add_option("--frames", f->frames, "clip length")->capture_default_str();
  sub->add_option("--seed", f->seed, "simulator seed")->capture_default_str();
  AddPipelineFlags(sub, &f->pipeline);
  return [f] {
    AllOptions options;
    ApplyPipelineFlags(f->pipeline, &options);
    SimulationOptions sim;
    sim.preset = f->preset;
    sim.frames = f->frames;
    sim.seed = f->seed;
    if (!ParseFrameSize(f->size, &sim.width, &sim.height)) {
      throw Error("--size \"" + f->size + "\": expected WIDTHxHEIGHT, e.g. 1280x720");
    }
    sim.gsd_m_per_px = options.pipeline.pipeline.gsd_m_per_px;
    sim.fps = options.pipeline.pipeline.fps;
    sim.Check();

    std::error_code ec;
    fs::create_directories(f->out, ec);
    if (!fs::is_directory(f->out)) throw Error(f->out + ": cannot create the output folder");
    const std::string clip = (fs::path(f->out) / "clip").string();
    InstallStopSignalHandlers();
    std::printf("simulating %d frames of '%s' (%dx%d, seed %d) into %s ...\n", sim.frames,
                sim.preset.c_str(), sim.width, sim.height, sim.seed, clip.c_str());
    std::fflush(stdout);
    WriteSimulation(sim, clip);
    const GroundTruth gt = ReadGroundTruth(clip + "/gt_moving.txt");

    struct Variant {
      std::string name;
      StackingMode stacking;
      bool baseline;
    };
    const StackingMode on =
        options.pipeline.pipeline.stacking == StackingMode::kOff ? StackingMode::kMedian
                                                                 : options.pipeline.pipeline.stacking;
    const std::vector<Variant> variants = {
        {"stacking off", StackingMode::kOff, false},
        {fmt::format("stacking {}", ToString(on)), on, false},
        {"baseline-diff", StackingMode::kOff, true}};
    std::vector<PipelineRunSummary> runs;
    for (const auto& v : variants) {
      PipelineConfig config = options.pipeline;
      config.pipeline.stacking = v.stacking;
      if (v.baseline) config.pipeline.method = DetectionMethod::kBaselineDiff;
      RunOutputs outputs;
      const std::string tag = v.baseline ? "baseline" : std::string(ToString(v.stacking));
      outputs.csv_path = (fs::path(f->out) / ("detections_" + tag + ".csv")).string();
      if (v.stacking != StackingMode::kOff) {
        outputs.video_path = (fs::path(f->out) / "annotated.mp4").string();
        outputs.dump_stacks_dir = (fs::path(f->out) / "stacks").string();
        outputs.dump_frames = {sim.frames / 2, sim.frames - 1};
        outputs.ground_truth = &gt;
      }
      auto source = FrameSource::Open(clip, options.input);
      std::printf("running %s (%s) ...\n", v.name.c_str(),
                  std::string(ToString(config.pipeline.method)).c_str());
      std::fflush(stdout);
      runs.push_back(RunPipeline(config, source.get(), outputs));
      std::fputs(FormatRunSummary(config, runs.back()).c_str(), stdout);
      if (runs.back().interrupted) throw Error("interrupted");
    }
    std::vector<std::pair<std::string, const PipelineRunSummary*>> columns;
    for (size_t i = 0; i < variants.size(); ++i) columns.emplace_back(variants[i].name, &runs[i]);
    std::printf("\n%s vs ground truth (%s):\n",
                std::string(ToString(options.pipeline.pipeline.method)).c_str(),
                (clip + "/gt_moving.txt").c_str());
    std::fputs(FormatMetricsTable(options.evaluation, gt, columns).c_str(), stdout);
    std::printf("\nwrote:\n  %s/annotated.mp4  (motion clusters cyan, stacks magenta, detections red,"
                " ground truth green)\n  %s/stacks/  (original area | stacked image per master)\n"
                "  %s/detections_*.csv  (MOTChallenge)\n  %s/  (the simulated clip: frames/, "
                "gt_moving.txt, homographies.txt, scene.toml)\n",
                f->out.c_str(), f->out.c_str(), f->out.c_str(), clip.c_str());
    return 0;
  };
}

const CommandRegistrar kRegistrar{
    "demo", "Simulate a short urban clip and run the pipeline on it (stacking off vs on)", SetUp};

}  // namespace
}  // namespace aerostack::cli
