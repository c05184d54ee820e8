// `aerostack experiment CONFIG`: the paper's parameter sweeps (Sec. 5.1,
// Fig. 11) as a command. Runs the pipeline for every cell of the grid in
// CONFIG (format: evaluation/experiment.h) on worker threads, resumably
// (finished cells in OUTPUT_DIR/results.csv are skipped), then draws the
// Fig. 11-style plots through gnuplot and prints the [[table]]s (also in
// OUTPUT_DIR/tables.md). `--table` only prints the tables of the stored
// results (read-only, so it may run beside a sweep in progress).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>

#include <fmt/core.h>

#include "aerostack/cli/command_registry.h"
#include "aerostack/cli/input_parameters.h"
#include "aerostack/cli/option_sets.h"
#include "aerostack/detection/detector_model.h"
#include "aerostack/evaluation/experiment.h"
#include "aerostack/evaluation/experiment_runner.h"
#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/io/config.h"
#include "aerostack/pipeline/runner.h"
#include "aerostack/simulation/sequence_writer.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"
#include "aerostack/util/stop_signal.h"

namespace aerostack::cli {
namespace {

namespace fs = std::filesystem;

// 64-bit FNV-1a of a file's bytes, folded into *hash; false if it does not
// open.
bool HashFile(const std::string& path, uint64_t* hash) {
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (in == nullptr) return false;
  unsigned char buf[1 << 16];
  for (size_t n; (n = std::fread(buf, 1, sizeof(buf), in)) > 0;) {
    for (size_t i = 0; i < n; ++i) *hash = (*hash ^ buf[i]) * 1099511628211ull;
  }
  std::fclose(in);
  return true;
}

// What computes an experiment's cells: this program and the shipped detector
// model (RunnerOptions::build_id); empty if the program cannot be read.
std::string BuildId() {
  uint64_t program = 14695981039346656037ull, model = program;
  if (!HashFile("/proc/self/exe", &program)) return "";
  const bool has_model = HashFile(DefaultDetectorModelPath(), &model);
  return fmt::format("program {:016x} model {}", program,
                     has_model ? fmt::format("{:016x}", model) : std::string("none"));
}

struct ExperimentFlags {
  std::string config;
  std::optional<int> threads;
  bool table = false;
};

// Option sets for one cell: everything `detect` knows plus the simulator's.
struct CellOptions {
  AllOptions all;
  SimulationOptions simulation;
  OptionSet simulation_set{SimulationOptions::kSection};
  CellOptions() { simulation.DescribeFields(&simulation_set); }
  std::vector<OptionSet*> Sets() {
    auto sets = all.Sets();
    sets.push_back(&simulation_set);
    return sets;
  }
};

struct PreparedSequence {
  std::string input;
  std::string gt;
  bool one_based = false;
  bool estimate_gsd = false;
  double gsd = 0, fps = 0;  // 0 = leave the cell's values
};

PreparedSequence Prepare(const Experiment& ex, const SequenceSpec& spec) {
  PreparedSequence p;
  if (spec.kind == SequenceSpec::Kind::kFiles) {
    p.input = spec.input;
    p.gt = spec.gt;
    p.one_based = spec.one_based;
    p.estimate_gsd = spec.estimate_gsd;
    return p;
  }
  CellOptions o;
  for (const auto& a : spec.simulation) ApplyAssignment(a.key + "=" + a.value, o.Sets());
  o.simulation.Check();
  const fs::path dir = fs::path(ex.output_dir) / "sequences" / spec.name;
  p.input = dir.string();
  p.gt = (dir / "gt_moving.txt").string();
  p.gsd = o.simulation.gsd_m_per_px;
  p.fps = o.simulation.fps;
  const std::string expected = FormatSimulationConfig(o.simulation);
  std::string existing;
  if (fs::exists(dir / "scene.toml") && fs::exists(p.gt)) {
    std::FILE* in = std::fopen((dir / "scene.toml").c_str(), "rb");
    char buf[8192];
    for (size_t n; in != nullptr && (n = std::fread(buf, 1, sizeof(buf), in)) > 0;) existing.append(buf, n);
    if (in != nullptr) std::fclose(in);
  }
  if (existing.find(expected) == std::string::npos) {
    LogInfo("simulating sequence {} into {}", spec.name, dir.string());
    SimulationWriteOptions write;
    write.progress = false;
    WriteSimulation(o.simulation, dir.string(), write);
  }
  return p;
}

CommandRun SetUp(CLI::App* sub) {
  auto f = std::make_shared<ExperimentFlags>();
  sub->add_option("config", f->config, "experiment TOML (see evaluation/experiment.h)")->required();
  sub->add_option("--threads", f->threads, "worker threads (overrides the file; 0 = all cores)");
  sub->add_flag("--table", f->table,
                "print the [[table]]s of the stored results (markdown) and run nothing");
  return [f] {
    const Experiment ex = ReadExperiment(f->config);
    {
      CellOptions scratch;
      ValidateExperiment(ex, scratch.Sets());
    }
    if (f->table) {
      const std::string path = (fs::path(ex.output_dir) / "results.csv").string();
      std::fputs(FormatExperimentTables(ex, ReadResults(path, ex.AxisNames())).c_str(), stdout);
      return 0;
    }
    std::error_code ec;
    fs::create_directories(ex.output_dir, ec);
    if (!fs::is_directory(ex.output_dir)) throw Error(ex.output_dir + ": cannot create output_dir");

    std::vector<PreparedSequence> sequences;
    for (const auto& spec : ex.sequences) sequences.push_back(Prepare(ex, spec));
    std::map<std::string, GroundTruth> gts;
    for (const auto& s : sequences) {
      GroundTruthReadOptions o;
      o.one_based = s.one_based;
      gts.emplace(s.gt, ReadGroundTruth(s.gt, o));
    }

    InstallStopSignalHandlers();
    const auto run_cell = [&](const Cell& cell) {
      CellOptions o;
      const auto sets = o.Sets();
      o.all.BeginGsdCapture();
      if (!ex.base_config.empty()) ApplyConfigFile(ex.base_config, sets);
      const PreparedSequence& seq = sequences[cell.sequence];
      if (seq.gsd > 0) o.all.pipeline.pipeline.gsd_m_per_px = seq.gsd;
      if (seq.fps > 0) o.all.pipeline.pipeline.fps = seq.fps;
      for (const auto& a : cell.assignments) {
        if (a.key.rfind("simulation.", 0) == 0) continue;  // applied when the sequence was made
        ApplyAssignment(a.key + "=" + a.value, sets);
      }
      o.all.EndGsdCapture(seq.estimate_gsd);
      // Cells run in parallel; each pipeline stays on one thread.
      o.all.pipeline.pipeline.threads = 1;
      o.all.Check();
      auto source = FrameSource::Open(seq.input, o.all.input);
      if (seq.gsd <= 0) ResolveInputParameters(seq.input, *source, PipelineFlags{}, &o.all);
      RunOutputs outputs;
      outputs.progress = false;
      const PipelineRunSummary run = RunPipeline(o.all.pipeline, source.get(), outputs);
      const cv::Size size = source->frame_size();
      return EvaluateSequence(o.all.evaluation, gts.at(seq.gt), run.frames_out, false,
                              Box{0, 0, double(size.width), double(size.height)})
          .result;
    };
    RunnerOptions runner;
    if (f->threads) runner.threads = *f->threads;
    runner.build_id = BuildId();
    const ExperimentReport report = RunExperiment(runner, ex, run_cell);
    const RunSummary& summary = report.summary;
    std::printf("cells %d: %d run now, %d already done, %d failed, %d not started (%.1f s)\n",
                summary.total, summary.finished, summary.skipped, summary.failed,
                summary.not_started, summary.seconds);
    for (const auto& failure : summary.failures) std::printf("failed: %s\n", failure.c_str());
    std::printf("results: %s\n", report.results_path.c_str());
    std::printf("tables: %s\n\n%s\n", report.tables_path.c_str(), report.tables.c_str());
    for (const auto& plot : report.plots) {
      if (plot.png_written) {
        std::printf("plot: %s\n", plot.png_path.c_str());
      } else {
        std::printf("plot data: %s (%s)\n", plot.data_path.c_str(), plot.message.c_str());
      }
    }
    return summary.failed > 0 ? 1 : (summary.not_started > 0 ? 130 : 0);
  };
}

const CommandRegistrar kRegistrar{
    "experiment", "Run a parameter sweep (Fig. 11) over sequences, resumable, with plots", SetUp};

}  // namespace
}  // namespace aerostack::cli
