// `aerostack simulate --preset urban --frames 400 --seed 1 --out DIR
//  [--video out.mp4] [--size 1920x1080] [--config scene.toml] [--set key=value]`
// Renders a synthetic sequence with exact ground truth (simulation stage)
// into DIR; see simulation/sequence_writer.h for the layout.
// Precedence: defaults < --config file < flags < --set.
#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "aerostack/cli/command_registry.h"
#include "aerostack/io/config.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/simulation/sequence_writer.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"
#include "aerostack/util/stop_signal.h"

namespace aerostack::cli {
namespace {

void ParseSize(const std::string& text, int* width, int* height) {
  if (!ParseFrameSize(text, width, height)) {
    throw Error(fmt::format("--size \"{}\": expected WIDTHxHEIGHT, e.g. 1920x1080", text));
  }
}

CommandRun SetUp(CLI::App* sub) {
  struct State {
    std::string preset, out, video, size, config, fault, preview;
    int frames = 0, seed = 0, preview_frame = 0;
    std::vector<std::string> assignments;
    bool no_frames = false, quiet_progress = false;
  };
  auto st = std::make_shared<State>();
  sub->add_option("--out", st->out,
                  "output folder (frames/, gt_*.txt, homographies.txt, "
                  "scene.toml)")
      ->required();
  sub->add_option("--preset", st->preset,
                  "urban|occlusion|parked|texture|overtake|turning|dense|calm|oblique");
  sub->add_option("--frames", st->frames, "number of frames");
  sub->add_option("--seed", st->seed, "random seed (same seed, same bytes)");
  sub->add_option("--size", st->size, "frame size WIDTHxHEIGHT (default 1280x720)");
  sub->add_option("--video", st->video, "also write a video (.mp4: mp4v, .avi: MJPG)");
  sub->add_flag("--no-frames", st->no_frames, "write no PNG frames (with --video)");
  sub->add_option("--fault", st->fault,
                  "inject a fault: black|uniform|cut|frozen|dropped|blur|fast_rotation|zoom");
  sub->add_option("--config", st->config, "scene.toml (or any config) to start from");
  sub->add_option("--set", st->assignments, "override one option: [simulation.]key=value");
  sub->add_option("--preview", st->preview,
                  "save one frame with its ground-truth boxes drawn (colour PNG)");
  sub->add_option("--preview-frame", st->preview_frame, "frame for --preview (default 0)");
  sub->add_flag("--no-progress", st->quiet_progress, "no progress line");
  return [st, sub] {
    SimulationOptions options;
    OptionSet set(SimulationOptions::kSection);
    options.DescribeFields(&set);
    if (!st->config.empty()) ApplyConfigFile(st->config, {&set});
    if (sub->count("--preset")) options.preset = st->preset;
    if (sub->count("--frames")) options.frames = st->frames;
    if (sub->count("--seed")) options.seed = st->seed;
    if (sub->count("--fault")) options.fault = st->fault;
    if (sub->count("--size")) ParseSize(st->size, &options.width, &options.height);
    for (std::string a : st->assignments) {
      const auto eq = a.find('=');
      if (eq != std::string::npos && a.substr(0, eq).find('.') == std::string::npos)
        a = std::string(SimulationOptions::kSection) + "." + a;
      ApplyAssignment(a, {&set});
    }
    options.Check();
    if (st->no_frames && st->video.empty())
      throw Error("--no-frames needs --video (otherwise nothing would be written)");
    SimulationWriteOptions write;
    write.write_frames = !st->no_frames;
    write.video_path = st->video;
    write.progress = !st->quiet_progress;
    write.preview_path = st->preview;
    write.preview_frame = st->preview_frame;
    InstallStopSignalHandlers();
    const SimulationWriteSummary s = WriteSimulation(options, st->out, write);
    std::printf(
        "wrote %d frames (%s, seed %d, %dx%d) to %s in %.1f s: %lld moving and %lld "
        "static boxes%s\n",
        s.frames, options.preset.c_str(), options.seed, options.width, options.height,
        st->out.c_str(), s.seconds, s.moving_boxes, s.static_boxes,
        s.stopped ? " (stopped early)" : "");
    return s.stopped ? 130 : 0;
  };
}

const CommandRegistrar kRegistrar{
    "simulate", "Render a synthetic aerial sequence with exact ground truth", SetUp};

}  // namespace
}  // namespace aerostack::cli
