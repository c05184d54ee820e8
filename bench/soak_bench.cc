// Soak benchmark ("long runs and resources"): 45,000 simulated
// frames (30 minutes at 25 Hz) at a small resolution with vehicles entering
// and leaving the view, through the pipeline with median stacking.
//
// Two phases (--mode both, the default; or runner / direct alone):
//   runner  RunPipeline (pipeline/runner.h) over a FrameSource that renders
//           simulator frames, writing MOT CSV and JSONL through the runner's
//           outputs. RSS (VmRSS of /proc/self/status) is sampled every
//           --every frames. Afterwards the files are read back: the JSONL
//           must hold one line per frame, frames 0..N-1 in order, and the
//           CSV exactly the JSONL's detections per frame.
//   direct  Pipeline::Process in a loop (same clip), printing every --every
//           frames RSS, live feature tracks, motion vectors and clusters,
//           masters, bytes held by stacks, track-to-master links, and the
//           moving vehicles in view / distinct vehicles seen so far (to show
//           that vehicles keep coming).
// RSS growth = (last sample - sample at the end of warm-up) / warm-up
// sample; warm-up = the first --warmup frames. It must stay below 5%.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/pipeline/pipeline.h"
#include "aerostack/pipeline/runner.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/timer.h"
#include "report_errors.h"

namespace aerostack {
namespace {

long ResidentKiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return -1;
}

struct Settings {
  std::string preset = "urban";
  int width = 320, height = 240;
  int frames = 45000;
  int seed = 7;
  int every = 2500;
  int warmup = 2500;
  int threads = 1;
  std::string out_dir = "soak_out";
};

SimulationOptions SimOptions(const Settings& s) {
  SimulationOptions options;
  options.preset = s.preset;
  options.width = s.width;
  options.height = s.height;
  options.frames = s.frames;
  options.seed = s.seed;
  return options;
}

// Simulator frames as a FrameSource; samples RSS every `every` frames.
class SimulatorSource : public FrameSource {
 public:
  explicit SimulatorSource(const Settings& s) : sim_(SimOptions(s)), settings_(s) {}
  bool Read(cv::Mat* gray) override {
    if (!sim_.Next(&frame_)) return false;
    frame_.image.copyTo(*gray);
    ++next_index_;
    if (next_index_ % settings_.every == 0) rss_.push_back({next_index_, ResidentKiB()});
    return true;
  }
  long long frame_count() const override { return settings_.frames; }
  double fps() const override { return 25.0; }
  cv::Size frame_size() const override { return {settings_.width, settings_.height}; }
  std::string Describe() const override { return "simulator " + settings_.preset; }
  const std::vector<std::pair<int, long>>& rss() const { return rss_; }

 private:
  Simulator sim_;
  Settings settings_;
  SimulatedFrame frame_;
  std::vector<std::pair<int, long>> rss_;  // (frames read, KiB)
};

double Growth(const std::vector<std::pair<int, long>>& rss, int warmup) {
  long base = -1;
  for (const auto& [frame, kib] : rss)
    if (frame >= warmup && base < 0) base = kib;
  if (base <= 0 || rss.empty()) return 0;
  return static_cast<double>(rss.back().second - base) / base;
}

// Detections per frame of the JSONL file, or an error message.
bool ReadJsonl(const std::string& path, std::vector<int>* per_frame, std::string* error) {
  std::ifstream in(path);
  std::string line;
  int expected = 0;
  while (std::getline(in, line)) {
    const size_t at = line.find("\"frame\":");
    if (at == std::string::npos) {
      *error = "line " + std::to_string(expected + 1) + " has no frame";
      return false;
    }
    const int frame = std::atoi(line.c_str() + at + 8);
    if (frame != expected) {
      *error = "line " + std::to_string(expected + 1) + " holds frame " + std::to_string(frame);
      return false;
    }
    int count = 0;
    for (size_t p = line.find("\"x\":"); p != std::string::npos; p = line.find("\"x\":", p + 1))
      ++count;
    per_frame->push_back(count);
    ++expected;
  }
  return true;
}

int RunnerPhase(const Settings& s) {
  std::filesystem::create_directories(s.out_dir);
  RunOutputs outputs;
  outputs.csv_path = s.out_dir + "/detections.csv";
  outputs.jsonl_path = s.out_dir + "/detections.jsonl";
  outputs.progress = false;
  outputs.keep_detections = false;
  PipelineConfig config;
  config.pipeline.stacking = StackingMode::kMedian;
  config.pipeline.threads = s.threads;
  SimulatorSource source(s);
  const long rss_start = ResidentKiB();
  Stopwatch watch;
  const PipelineRunSummary summary = RunPipeline(config, &source, outputs);
  const double seconds = watch.ElapsedMs() / 1000.0;
  std::printf("\n## runner phase: RunPipeline -> %s, %s\n", outputs.csv_path.c_str(),
              outputs.jsonl_path.c_str());
  std::printf(
      "frames %lld in %.1f s (%.1f fps incl. simulation), detections %lld, unregistered "
      "frames %lld, stacked patches %lld of %lld\n",
      summary.frames, seconds, summary.frames / seconds, summary.detections,
      summary.unregistered_frames, summary.stacked_patches, summary.patches);
  std::printf("RSS KiB: start %ld", rss_start);
  for (const auto& [frame, kib] : source.rss()) std::printf(" | %d: %ld", frame, kib);
  const double growth = Growth(source.rss(), s.warmup);
  std::printf("\nRSS growth after warm-up (%d frames): %+.2f%%  %s\n", s.warmup, 100 * growth,
              growth < 0.05 ? "OK (< 5%)" : "FAIL (>= 5%)");

  std::vector<int> jsonl;
  std::string error;
  bool ok = growth < 0.05;
  if (!ReadJsonl(outputs.jsonl_path, &jsonl, &error)) {
    std::printf("JSONL: FAIL %s\n", error.c_str());
    ok = false;
  } else {
    const bool every_frame =
        static_cast<long long>(jsonl.size()) == summary.frames && summary.frames == s.frames;
    std::printf("JSONL: %zu lines for %lld frames (frames 0..%zu in order)  %s\n", jsonl.size(),
                summary.frames, jsonl.size() - 1, every_frame ? "OK" : "FAIL");
    ok = ok && every_frame;
  }
  std::map<int, int> csv;
  long long csv_lines = 0;
  {
    std::ifstream in(outputs.csv_path);
    std::string line;
    while (std::getline(in, line)) {
      ++csv[std::atoi(line.c_str())];
      ++csv_lines;
    }
  }
  long long mismatched = 0, jsonl_total = 0;
  for (size_t f = 0; f < jsonl.size(); ++f) {
    jsonl_total += jsonl[f];
    const auto it = csv.find(static_cast<int>(f));
    if ((it == csv.end() ? 0 : it->second) != jsonl[f]) ++mismatched;
  }
  const bool csv_ok =
      mismatched == 0 && csv_lines == jsonl_total && csv_lines == summary.detections;
  std::printf(
      "CSV: %lld lines, JSONL %lld detections, summary %lld, frames with a different "
      "count %lld  %s\n",
      csv_lines, jsonl_total, summary.detections, mismatched, csv_ok ? "OK" : "FAIL");
  return ok && csv_ok ? 0 : 1;
}

int DirectPhase(const Settings& s) {
  PipelineConfig config;
  config.pipeline.stacking = StackingMode::kMedian;
  config.pipeline.threads = s.threads;
  Pipeline pipeline(config);
  Simulator sim(SimOptions(s));
  SimulatedFrame frame;
  FrameResult result;
  std::set<int> seen_ids;
  std::vector<std::pair<int, long>> rss;
  long long block_moving = 0, block_tp = 0, block_gt = 0, block_unreg = 0;
  size_t max_masters = 0, max_stack_bytes = 0;
  const EvaluationOptions eval;
  std::printf(
      "\n## direct phase: Pipeline::Process, every %d frames (block = since the last "
      "row)\n",
      s.every);
  std::printf("%7s %9s %7s %7s %8s %7s %10s %7s %9s %9s %7s %7s\n", "frame", "RSS_KiB", "tracks",
              "vectors", "clusters", "masters", "stack_KiB", "links", "moving/f", "seen_ids",
              "recall", "unreg");
  Stopwatch watch;
  int n = 0;
  while (sim.Next(&frame)) {
    pipeline.Process(frame.image, &result);
    ++n;
    std::vector<GtObject> gt;
    for (const auto& o : frame.objects)
      if (o.moving) {
        gt.push_back(o.gt);
        seen_ids.insert(o.gt.id);
      }
    block_moving += static_cast<long long>(gt.size());
    std::vector<Box> boxes;
    for (const auto& d : result.detections) boxes.push_back(d.box);
    const FrameMatch m = MatchFrame(eval, frame.index, gt, boxes);
    block_tp += m.tp();
    block_gt += m.num_gt;
    block_unreg += !result.motion.registered;
    const StackManager* stacks = pipeline.stacks();
    max_masters = std::max(max_masters, stacks->masters().size());
    max_stack_bytes = std::max(max_stack_bytes, stacks->memory_bytes());
    if (n % s.every == 0) {
      rss.push_back({n, ResidentKiB()});
      std::printf("%7d %9ld %7d %7zu %8zu %7zu %10.1f %7zu %9.2f %9zu %7.3f %7lld\n", n,
                  rss.back().second, result.motion.tracked_features, result.motion.vectors.size(),
                  result.motion.clusters.size(), stacks->masters().size(),
                  stacks->memory_bytes() / 1024.0, stacks->tracked_links(),
                  static_cast<double>(block_moving) / s.every, seen_ids.size(),
                  block_gt > 0 ? static_cast<double>(block_tp) / block_gt : 1.0, block_unreg);
      std::fflush(stdout);
      block_moving = block_tp = block_gt = block_unreg = 0;
    }
  }
  const double seconds = watch.ElapsedMs() / 1000.0;
  const double growth = Growth(rss, s.warmup);
  std::printf(
      "frames %d in %.1f s (%.1f fps incl. simulation); max masters %zu, max stack memory "
      "%.1f KiB\n",
      n, seconds, n / seconds, max_masters, max_stack_bytes / 1024.0);
  std::printf("RSS growth after warm-up (%d frames): %+.2f%%  %s\n", s.warmup, 100 * growth,
              growth < 0.05 ? "OK (< 5%)" : "FAIL (>= 5%)");
  return growth < 0.05 ? 0 : 1;
}

int Main(int argc, char** argv) {
  Settings s;
  std::string size = "320x240";
  std::string mode = "both";
  CLI::App app{"soak_bench: memory, pruning and output completeness over a long simulated run"};
  app.add_option("--frames", s.frames, "frames (45000 = 30 min at 25 Hz)");
  app.add_option("--preset", s.preset, "simulator preset");
  app.add_option("--size", size, "WxH");
  app.add_option("--seed", s.seed, "simulator seed");
  app.add_option("--every", s.every, "report / RSS sample interval, frames")
      ->check(CLI::PositiveNumber);
  app.add_option("--warmup", s.warmup, "frames before the RSS reference sample");
  app.add_option("--threads", s.threads, "pipeline threads");
  app.add_option("--out", s.out_dir, "folder for the runner phase's CSV and JSONL");
  app.add_option("--mode", mode, "both | runner | direct")
      ->check(CLI::IsMember({"both", "runner", "direct"}));
  CLI11_PARSE(app, argc, argv);
  if (!ParseFrameSize(size, &s.width, &s.height)) {
    std::fprintf(stderr, "--size must be WxH\n");
    return 2;
  }
  std::printf(
      "# soak_bench --frames %d --preset %s --size %dx%d --seed %d --every %d --warmup %d "
      "--threads %d --mode %s (pipeline: segmentation, median stacking)\n",
      s.frames, s.preset.c_str(), s.width, s.height, s.seed, s.every, s.warmup, s.threads,
      mode.c_str());
  int rc = 0;
  if (mode != "direct") rc |= RunnerPhase(s);
  if (mode != "runner") rc |= DirectPhase(s);
  std::printf("\nsoak_bench: %s\n", rc == 0 ? "PASS" : "FAIL");
  return rc;
}

}  // namespace
}  // namespace aerostack

int main(int argc, char** argv) {
  return aerostack::RunReportingErrors(aerostack::Main, argc, argv);
}
