// Line plots of sweep results in the style of the paper's Fig. 11 (f-score
// against a swept parameter, one line per stack arrangement), drawn by
// gnuplot: for each figure a data file (<base>.dat), a script (<base>.gp)
// and, when gnuplot is on PATH, the image (<base>.png, pngcairo). Without
// gnuplot the data and script are still written and the outcome says so in
// one line (run `gnuplot <base>.gp` later).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "aerostack/evaluation/experiment.h"
#include "aerostack/evaluation/results_store.h"

namespace aerostack {

struct PlotPoint {
  double x = 0;         // position on the x axis
  std::string x_label;  // tick label for categorical axes
  double y = 0;
};

struct PlotSeries {
  std::string name;
  std::vector<PlotPoint> points;  // sorted by x
};

struct PlotFigure {
  std::string name;  // file-name part, e.g. "f_score_vs_stacking.h_min_seq1"
  std::string title;
  std::string x_label;
  std::string y_label;
  bool categorical_x = false;  // x values are indices, ticks show x_label
  bool log_x = false;          // logarithmic x axis (sweeps such as H_min 10..250)
  std::vector<PlotSeries> series;
};

struct PlotOutcome {
  std::string data_path, script_path, png_path;
  bool png_written = false;
  std::string message;  // one line when no PNG was made
};

// Absolute path of the gnuplot executable on PATH, if any.
std::optional<std::string> FindGnuplot();

// Writes <base>.dat and <base>.gp and runs gnuplot (if found) to make
// <base>.png. Throws aerostack::Error if the files cannot be written.
PlotOutcome WritePlot(const PlotFigure& figure, const std::string& base_path);

// Figures for one plot spec from stored rows: one per sequence and per
// combination of the axes that are neither x nor series, plus one pooled
// over all sequences when there are several (counts summed, so pooled
// precision / recall / f-score / N-MODA are micro-averaged; pooled N-MODP is
// the mean of the cells' values). A positive numeric x axis spanning a
// factor >= 20 is drawn logarithmic.
std::vector<PlotFigure> FiguresFromRows(const Experiment& experiment, const PlotSpec& spec,
                                        const std::vector<StoredRow>& rows);

}  // namespace aerostack
