#include "aerostack/evaluation/experiment_runner.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include "aerostack/evaluation/results_table.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/util/atomic_file.h"
#include "aerostack/util/error.h"
#include "aerostack/util/progress.h"
#include "aerostack/util/stop_signal.h"
#include "aerostack/util/timer.h"

namespace aerostack {

RunSummary RunCells(const RunnerOptions& options, const std::vector<Cell>& cells,
                    const CellFunction& run_cell, ResultsStore* store) {
  Stopwatch total_watch;
  RunSummary summary;
  summary.total = static_cast<int>(cells.size());
  std::vector<const Cell*> pending;
  for (const Cell& c : cells) {
    if (store->Has(c.key)) {
      ++summary.skipped;
    } else {
      pending.push_back(&c);
    }
  }
  int threads =
      options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min(threads, static_cast<int>(pending.size())));

  ProgressLine progress("cells", static_cast<long long>(pending.size()));
  if (!options.progress) progress.set_enabled(false);
  std::atomic<size_t> next{0};
  std::mutex mutex;  // guards summary and progress
  long long done = 0;
  auto worker = [&] {
    while (true) {
      if (StopRequested()) return;
      const size_t i = next.fetch_add(1);
      if (i >= pending.size()) return;
      const Cell& cell = *pending[i];
      Stopwatch watch;
      std::string failure;
      try {
        const EvaluationResult result = run_cell(cell);
        // A cell running when SIGINT/SIGTERM arrived stopped early: its
        // metrics cover part of the sequence, so it is not stored and runs
        // again on resume.
        if (StopRequested()) return;
        store->Append(cell, result, watch.ElapsedMs() / 1000.0);
      } catch (const std::exception& e) {
        failure = "cell " + cell.key + ": " + e.what();
      }
      std::lock_guard<std::mutex> lock(mutex);
      if (failure.empty()) {
        ++summary.finished;
      } else {
        ++summary.failed;
        summary.failures.push_back(failure);
      }
      progress.Update(++done);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  if (!pending.empty()) worker();
  for (auto& t : pool) t.join();
  progress.Finish();
  summary.not_started = static_cast<int>(pending.size()) - summary.finished - summary.failed;
  summary.seconds = total_watch.ElapsedMs() / 1000.0;
  return summary;
}

namespace {

// Throws aerostack::Error if results_path holds finished cells and its
// sidecar names another build (or none); otherwise records build_id there.
void CheckBuild(const std::string& results_path, const std::string& build_id, size_t rows) {
  const std::string sidecar = results_path + ".build";
  std::string recorded;
  if (std::filesystem::exists(sidecar)) {
    recorded = ReadTextFile(sidecar, "results build");
    while (!recorded.empty() && (recorded.back() == '\n' || recorded.back() == '\r')) {
      recorded.pop_back();
    }
  }
  if (recorded == build_id) return;
  if (rows > 0) {
    throw Error(results_path + ": its " + std::to_string(rows) +
                " finished cells were computed by " +
                (recorded.empty() ? std::string("an unrecorded") : std::string("another")) +
                " aerostack build; delete it or choose another output_dir to run them again "
                "(--table still prints them)");
  }
  WriteFileAtomically(sidecar, build_id + "\n");
}

}  // namespace

ExperimentReport RunExperiment(const RunnerOptions& options, const Experiment& experiment,
                               const CellFunction& run_cell) {
  std::error_code ec;
  std::filesystem::create_directories(experiment.output_dir, ec);
  if (ec || !std::filesystem::is_directory(experiment.output_dir)) {
    throw Error(experiment.source + ": cannot create output_dir " + experiment.output_dir +
                (ec ? ": " + ec.message() : std::string()));
  }
  ExperimentReport report;
  report.results_path = (std::filesystem::path(experiment.output_dir) / "results.csv").string();
  ResultsStore store(report.results_path, experiment.AxisNames());
  if (!options.build_id.empty()) {
    CheckBuild(report.results_path, options.build_id, store.Rows().size());
  }
  RunnerOptions run_options = options;
  if (run_options.threads <= 0) run_options.threads = experiment.threads;
  report.summary = RunCells(run_options, experiment.Cells(), run_cell, &store);
  const std::vector<StoredRow> rows = store.Rows();
  for (const PlotSpec& spec : experiment.plots) {
    for (const PlotFigure& figure : FiguresFromRows(experiment, spec, rows)) {
      report.plots.push_back(
          WritePlot(figure, (std::filesystem::path(experiment.output_dir) / figure.name).string()));
    }
  }
  report.tables = FormatExperimentTables(experiment, rows);
  report.tables_path = (std::filesystem::path(experiment.output_dir) / "tables.md").string();
  WriteFileAtomically(report.tables_path, report.tables);
  return report;
}

std::string FormatExperimentTables(const Experiment& experiment,
                                   const std::vector<StoredRow>& rows) {
  std::string out;
  for (const TableSpec& spec : experiment.tables) {
    if (!out.empty()) out += "\n";
    out += FormatMarkdownTable(BuildResultsTable(experiment, spec, rows));
  }
  return out;
}

}  // namespace aerostack
