// Runs the cells of an experiment on worker threads, skipping cells the
// results store already holds, appending each finished cell at once, and
// drawing a progress line with ETA (util/progress.h). The cell function is
// the caller's (the pipeline for `aerostack experiment`, a fake in tests); it
// must be safe to call from several threads at once.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "aerostack/evaluation/experiment.h"
#include "aerostack/evaluation/metrics.h"
#include "aerostack/evaluation/plot.h"
#include "aerostack/evaluation/results_store.h"

namespace aerostack {

using CellFunction = std::function<EvaluationResult(const Cell&)>;

struct RunnerOptions {
  int threads = 0;       // 0 = std::thread::hardware_concurrency()
  bool progress = true;  // progress line on stderr (only drawn on a terminal)
  // What computes the cells (for `aerostack experiment`, a hash of the
  // program and the shipped detector model); empty = not checked. It is kept
  // beside the results (results.csv.build), and RunExperiment refuses to
  // resume a results file whose finished cells another build computed: their
  // figures would silently stand for code that no longer runs.
  std::string build_id;
};

struct RunSummary {
  int total = 0;
  int skipped = 0;                    // already in the store
  int finished = 0;                   // run and stored now
  int failed = 0;                     // threw; not stored, so a rerun retries them
  int not_started = 0;                // left because a stop was requested (SIGINT/SIGTERM)
  std::vector<std::string> failures;  // "cell KEY: message"
  double seconds = 0.0;
};

// A cell that throws is reported in the summary and the others go on.
// A stop request (util/stop_signal.h) lets running cells finish, stores
// them, and starts no new cell.
RunSummary RunCells(const RunnerOptions& options, const std::vector<Cell>& cells,
                    const CellFunction& run_cell, ResultsStore* store);

struct ExperimentReport {
  std::string results_path;  // <output_dir>/results.csv
  RunSummary summary;
  std::vector<PlotOutcome> plots;
  std::string tables_path;  // <output_dir>/tables.md
  std::string tables;       // every [[table]] as markdown (results_table.h)
};

// The whole sweep: creates output_dir, opens (or resumes) results.csv, runs
// the missing cells (threads: options.threads, else experiment.threads, else
// all cores) and draws every plot spec from all stored rows (after a stop
// request too, so partial sweeps are plotted). Plot files are
// <output_dir>/<figure name>.{dat,gp,png}; the tables go to
// <output_dir>/tables.md. Throws aerostack::Error if the output folder or
// results file cannot be used.
ExperimentReport RunExperiment(const RunnerOptions& options, const Experiment& experiment,
                               const CellFunction& run_cell);

// Every table spec of the experiment over `rows`, as markdown, separated by
// a blank line.
std::string FormatExperimentTables(const Experiment& experiment,
                                   const std::vector<StoredRow>& rows);

}  // namespace aerostack
