// End-to-end speed, memory and accuracy of the pipeline: per-stage
// ms/frame, fps, peak RSS and f-score on simulated `urban` and `dense` clips
// at 1280x720 and 1920x1080, median stacking, both methods, 1 thread and all
// cores, plus the frame-differencing baseline -- all on identical frames in
// the same run; also the search patches per frame and the detection step's
// wall time per patch (time per ROI). Each configuration runs in
// its own child process so its peak RSS is its own. Input is an MJPEG video
// (decoded on the read-ahead thread), as a user's file would be.
//
//   build/bench/pipeline_bench [--frames 150] [--sizes 1280x720,1920x1080]
//                              [--presets urban,dense] [--cache DIR]
//                              [--set section.key=value ...] [--quick]
//
// Peer column: when the environment variable AEROSTACK_PEER_CMD holds a
// shell command, it runs once per clip on the same MJPEG file, with {video},
// {frames}, {width} and {height} replaced by the clip's path, length and
// size, and is timed as a whole process (start to exit). The table then
// gains `process fps` (each configuration's child process timed the same
// way: pipeline set-up, model loading, decoding and processing, without the
// scoring) and `x peer` (process fps / the peer's fps), and a row for the
// peer. Without the variable these columns are absent.
//
// `CPU ms/frame` is the CPU time of all the child's threads (decoding
// included) per frame: unlike fps it hardly changes with other load on the
// machine.
//
// Clips are cached under --cache by preset, size and length, and rendered
// again when their scene.toml differs from the simulator's current config.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/io/config.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/pipeline/runner.h"
#include "aerostack/simulation/sequence_writer.h"
#include "peak_rss.h"
#include "aerostack/util/timer.h"

namespace fs = std::filesystem;
using namespace aerostack;

namespace {

struct Config {
  DetectionMethod method;
  StackingMode stacking;
  int threads;  // 0 = all cores
};

struct Row {
  double fps = 0, peak_rss_mb = 0, f_score = 0, precision = 0, recall = 0;
  double process_s = 0;  // from the child's start to the end of its run, before scoring
  double cpu_ms = 0;     // CPU time of the child's threads per frame (user + system)
  double read_wait_ms = 0;
  double patches_per_frame = 0;  // search patches (motion ROIs and stacks) detection ran on
  std::vector<std::pair<std::string, double>> stage_ms;  // per frame
};

// Option assignments from --set, applied to every configuration.
std::vector<std::string> g_assignments;

void ApplyAssignments(PipelineConfig* config) {
  const std::vector<std::unique_ptr<OptionSet>> owned = BindOptionSets(config);
  std::vector<OptionSet*> sets;
  for (auto& s : owned) sets.push_back(s.get());
  for (const auto& a : g_assignments) ApplyAssignment(a, sets);
  config->Check();
}

// Runs one configuration in this (child) process and writes a Row as text.
std::string RunOne(const Config& c, const std::string& video, const std::string& gt_path) {
  Stopwatch process;
  PipelineConfig config;
  ApplyAssignments(&config);
  config.pipeline.method = c.method;
  config.pipeline.stacking = c.stacking;
  config.pipeline.threads = c.threads;
  auto source = FrameSource::Open(video);
  RunOutputs outputs;
  outputs.progress = false;
  const PipelineRunSummary run = RunPipeline(config, source.get(), outputs);
  const double process_s = process.ElapsedMs() / 1000.0;
  rusage run_usage{};
  getrusage(RUSAGE_SELF, &run_usage);
  const auto seconds = [](const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; };
  const double cpu_ms =
      1000.0 * (seconds(run_usage.ru_utime) + seconds(run_usage.ru_stime)) / run.frames;
  const GroundTruth gt = ReadGroundTruth(gt_path);
  const EvaluationResult r = EvaluateSequence(EvaluationOptions{}, gt, run.frames_out).result;
  std::string text = fmt::format("{} {} {} {} {} {} {} {} {}\n", run.fps, bench::PeakRssMb(),
                                 r.f_score, r.precision, r.recall, run.read_ms / run.frames,
                                 static_cast<double>(run.patches) / run.frames, process_s, cpu_ms);
  for (const auto& [stage, ms] : run.stage_ms.totals()) {
    std::string name = stage;
    for (char& ch : name)
      if (ch == ' ') ch = '_';
    text += fmt::format("{} {}\n", name, ms / run.frames);
  }
  return text;
}

Row RunInChild(const Config& c, const std::string& video, const std::string& gt) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    std::string text;
    try {
      text = RunOne(c, video, gt);
    } catch (const std::exception& e) {
      text = std::string("error ") + e.what() + "\n";
    }
    (void)!write(fds[1], text.data(), text.size());
    close(fds[1]);
    _exit(0);
  }
  close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof(buf))) > 0;) text.append(buf, n);
  close(fds[0]);
  waitpid(pid, nullptr, 0);
  if (text.rfind("error", 0) == 0 || text.empty()) throw std::runtime_error("child: " + text);
  Row row;
  std::istringstream in(text);
  in >> row.fps >> row.peak_rss_mb >> row.f_score >> row.precision >> row.recall >> row.read_wait_ms >>
      row.patches_per_frame >> row.process_s >> row.cpu_ms;
  for (std::string name; in >> name;) {
    double ms = 0;
    in >> ms;
    row.stage_ms.emplace_back(name, ms);
  }
  return row;
}

// AEROSTACK_PEER_CMD with the clip's fields filled in.
std::string PeerCommand(std::string command, const std::string& video, int frames, int w, int h) {
  const std::pair<std::string, std::string> fields[] = {{"{video}", video},
                                                        {"{frames}", std::to_string(frames)},
                                                        {"{width}", std::to_string(w)},
                                                        {"{height}", std::to_string(h)}};
  for (const auto& [key, value] : fields) {
    for (size_t at = command.find(key); at != std::string::npos;
         at = command.find(key, at + value.size())) {
      command.replace(at, key.size(), value);
    }
  }
  return command;
}

// Wall-clock seconds of `command` as a whole process (sh -c, output
// discarded), or a negative value if it fails.
double TimePeer(const std::string& command) {
  Stopwatch watch;
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) {
      dup2(null, 1);
      dup2(null, 2);
    }
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (pid < 0) return -1;
  int status = 0;
  waitpid(pid, &status, 0);
  const double seconds = watch.ElapsedMs() / 1000.0;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? seconds : -1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"aerostack end-to-end pipeline benchmark"};
  int frames = 150;
  std::string sizes = "1280x720,1920x1080", presets = "urban,dense";
  std::string methods = "segmentation,detector";
  std::string cache = (fs::temp_directory_path() / "aerostack_bench_cache").string();
  bool no_baseline = false, quick = false;
  app.add_option("--frames", frames, "frames per clip")->capture_default_str();
  app.add_option("--sizes", sizes, "comma-separated WIDTHxHEIGHT")->capture_default_str();
  app.add_option("--presets", presets, "comma-separated simulator presets")->capture_default_str();
  app.add_option("--methods", methods, "segmentation,detector")->capture_default_str();
  app.add_option("--cache", cache, "folder for the simulated clips")->capture_default_str();
  app.add_flag("--no-baseline", no_baseline, "skip the baseline-diff rows");
  app.add_flag("--quick", quick,
               "only the median-stacking rows on all cores (no 1-thread, stacking-off or "
               "baseline rows)");
  app.add_option("--set", g_assignments, "override a pipeline option: section.key=value");
  CLI11_PARSE(app, argc, argv);
  try {
    PipelineConfig check;
    ApplyAssignments(&check);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipeline_bench: %s\n", e.what());
    return 2;
  }

  const char* peer_env = std::getenv("AEROSTACK_PEER_CMD");
  const std::string peer_cmd = peer_env != nullptr ? peer_env : "";
  const bool peer = !peer_cmd.empty();
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  std::printf("# aerostack pipeline benchmark: %d frames per clip, %d cores\n", frames, cores);
  std::string set_text;
  for (const auto& a : g_assignments) set_text += " --set " + a;
  std::printf("# command: pipeline_bench --frames %d --sizes %s --presets %s --methods %s%s%s\n",
              frames, sizes.c_str(), presets.c_str(), methods.c_str(), quick ? " --quick" : "",
              set_text.c_str());
  if (peer) std::printf("# peer (AEROSTACK_PEER_CMD): %s\n", peer_cmd.c_str());
  std::printf("| size | preset | method | stacking | threads | fps |%s CPU ms/frame | ms/frame by stage | patches/frame | detection ms/patch | read wait | peak RSS MB | P | R | f |\n",
              peer ? " process fps | x peer |" : "");
  std::printf("|---|---|---|---|---|---|%s---|---|---|---|---|---|---|---|---|\n", peer ? "---|---|" : "");
  for (const auto& size : SplitFields(sizes)) {
    int w = 0, h = 0;
    if (!ParseFrameSize(size, &w, &h)) {
      std::fprintf(stderr, "bad size %s\n", size.c_str());
      return 2;
    }
    for (const auto& preset : SplitFields(presets)) {
      const fs::path dir = fs::path(cache) / fmt::format("{}_{}x{}_{}", preset, w, h, frames);
      const std::string video = (dir / "clip.avi").string();
      const std::string gt = (dir / "gt_moving.txt").string();
      SimulationOptions sim;
      sim.preset = preset;
      sim.width = w;
      sim.height = h;
      sim.frames = frames;
      sim.seed = 1;
      const fs::path scene = dir / "scene.toml";
      if (!fs::exists(video) || !fs::exists(gt) || !fs::exists(scene) ||
          ReadTextFile(scene.string(), "scene") != FormatSimulationConfig(sim)) {
        SimulationWriteOptions write;
        write.write_frames = false;
        write.video_path = video;
        write.progress = false;
        fs::create_directories(dir);
        WriteSimulation(sim, dir.string(), write);
      }
      double peer_fps = 0;
      if (peer) {
        const std::string command = PeerCommand(peer_cmd, video, frames, w, h);
        const double seconds = TimePeer(command);
        if (seconds <= 0) {
          std::fprintf(stderr, "error: peer command failed: %s\n", command.c_str());
          return 2;
        }
        peer_fps = frames / seconds;
        std::printf("| %dx%d | %s | peer | - | - | - | %.1f | 1.00 | - | - | - | - | - | - | - | - | - |\n", w,
                    h, preset.c_str(), peer_fps);
        std::fflush(stdout);
      }
      std::vector<Config> configs;
      for (const auto& m : SplitFields(methods)) {
        DetectionMethod method;
        if (!FromString(m, &method)) {
          std::fprintf(stderr, "bad method %s\n", m.c_str());
          return 2;
        }
        if (!quick) configs.push_back({method, StackingMode::kMedian, 1});
        configs.push_back({method, StackingMode::kMedian, 0});
        if (!quick) configs.push_back({method, StackingMode::kOff, 0});
      }
      if (!no_baseline && !quick) configs.push_back({DetectionMethod::kBaselineDiff, StackingMode::kOff, 0});
      for (const auto& c : configs) {
        const Row row = RunInChild(c, video, gt);
        std::string stages, per_patch = "-";
        for (const auto& [name, ms] : row.stage_ms) {
          stages += fmt::format("{} {:.1f}; ", name, ms);
          // Wall time of the detection step over the patches it ran on.
          if (name == "detection" && row.patches_per_frame > 0) {
            per_patch = fmt::format("{:.3f}", ms / row.patches_per_frame);
          }
        }
        std::string peer_columns;
        if (peer) {
          const double process_fps = row.process_s > 0 ? frames / row.process_s : 0;
          peer_columns = fmt::format(" {:.1f} | {:.2f} |", process_fps, process_fps / peer_fps);
        }
        std::printf("| %dx%d | %s | %s | %s | %s | %.1f |%s %.1f | %s | %.1f | %s | %.1f | %.0f | %.3f | %.3f | %.3f |\n",
                    w, h, preset.c_str(), std::string(ToString(c.method)).c_str(),
                    std::string(ToString(c.stacking)).c_str(),
                    c.threads == 0 ? fmt::format("all ({})", cores).c_str() : "1", row.fps,
                    peer_columns.c_str(), row.cpu_ms, stages.c_str(), row.patches_per_frame, per_patch.c_str(), row.read_wait_ms,
                    row.peak_rss_mb, row.precision, row.recall, row.f_score);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
